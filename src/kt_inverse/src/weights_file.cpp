#include "kt_inverse/weights_file.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>

namespace kt_inverse {

// ---- CRC-32 (zlib) ----
namespace {
std::array<uint32_t, 256> makeCrcTable() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
}  // namespace

uint32_t crc32Update(uint32_t crc, const void* data, std::size_t n) {
  static const std::array<uint32_t, 256> table = makeCrcTable();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

const NamedTensor* WeightsFile::find(const std::string& name) const {
  for (const auto& t : tensors)
    if (t.name == name) return &t;
  return nullptr;
}

// ---- expected layout ----
std::vector<TensorSpec> expectedGptTensors(const GptConfig& c) {
  validateConfig(c);
  const auto d = static_cast<uint32_t>(c.n_embd);
  const auto in = static_cast<uint32_t>(c.token_dim);
  const auto out = static_cast<uint32_t>(c.output_dim);
  const auto feat = static_cast<uint32_t>(unmaskedFeatures(c));
  std::vector<TensorSpec> s;
  s.push_back({"tok_emb.weight", {d, in}});
  s.push_back({"tok_emb.bias", {d}});
  if (c.positions == GptConfig::Positions::kLearned) s.push_back({"pos_emb", {static_cast<uint32_t>(c.block_size), d}});
  for (int i = 0; i < c.n_layer; ++i) {
    const std::string b = "blocks." + std::to_string(i) + ".";
    s.push_back({b + "ln1.weight", {d}});
    s.push_back({b + "ln1.bias", {d}});
    s.push_back({b + "attn.qkv.weight", {3 * d, d}});
    s.push_back({b + "attn.qkv.bias", {3 * d}});
    s.push_back({b + "attn.proj.weight", {d, d}});
    s.push_back({b + "attn.proj.bias", {d}});
    s.push_back({b + "ln2.weight", {d}});
    s.push_back({b + "ln2.bias", {d}});
    s.push_back({b + "mlp.fc.weight", {4 * d, d}});
    s.push_back({b + "mlp.fc.bias", {4 * d}});
    s.push_back({b + "mlp.proj.weight", {d, 4 * d}});
    s.push_back({b + "mlp.proj.bias", {d}});
  }
  s.push_back({"ln_f.weight", {d}});
  s.push_back({"ln_f.bias", {d}});
  s.push_back({"head.weight", {out, d}});
  s.push_back({"head.bias", {out}});
  s.push_back({"norm.input_mean", {feat}});
  s.push_back({"norm.input_std", {feat}});
  s.push_back({"norm.output_mean", {out}});
  s.push_back({"norm.output_std", {out}});
  return s;
}

std::vector<TensorSpec> expectedFfnnTensors(const FfnnConfig& c) {
  validateConfig(c);
  const auto in = static_cast<uint32_t>(c.input_dim);
  const auto h = static_cast<uint32_t>(c.hidden);
  const auto out = static_cast<uint32_t>(c.output_dim);
  std::vector<TensorSpec> s;
  for (int k = 0; k <= c.hidden_layers; ++k) {
    const std::string b = "fc." + std::to_string(k) + ".";
    const uint32_t rows = k == c.hidden_layers ? out : h;
    const uint32_t cols = k == 0 ? in : h;
    s.push_back({b + "weight", {rows, cols}});
    s.push_back({b + "bias", {rows}});
  }
  s.push_back({"norm.input_mean", {in}});
  s.push_back({"norm.input_std", {in}});
  s.push_back({"norm.output_mean", {out}});
  s.push_back({"norm.output_std", {out}});
  return s;
}

std::vector<TensorSpec> expectedTensors(const WeightsFile& w) {
  if (w.kind == ModelKind::kFfnn) return expectedFfnnTensors(w.ffnn);
  GptConfig c = w.gpt;
  c.positions = w.kind == ModelKind::kGptWindow ? GptConfig::Positions::kLearned : GptConfig::Positions::kAlibi;
  return expectedGptTensors(c);
}

namespace {
std::string shapeString(const std::vector<uint32_t>& s) {
  std::string r = "[";
  for (std::size_t i = 0; i < s.size(); ++i) r += (i ? ", " : "") + std::to_string(s[i]);
  return r + "]";
}

std::size_t elementCount(const std::vector<uint32_t>& s) {
  std::size_t n = 1;
  for (uint32_t v : s) n *= v;
  return n;
}

void validateAgainst(const WeightsFile& w, const std::vector<TensorSpec>& expected, const std::string& source) {
  std::vector<std::string> problems;
  std::map<std::string, int> seen;
  for (const auto& t : w.tensors) ++seen[t.name];
  for (const auto& [name, count] : seen)
    if (count > 1) problems.push_back("tensor '" + name + "' appears " + std::to_string(count) + " times");
  std::map<std::string, const TensorSpec*> byName;
  for (const auto& e : expected) byName[e.name] = &e;
  for (const auto& e : expected) {
    const NamedTensor* t = w.find(e.name);
    if (!t) {
      problems.push_back("missing tensor '" + e.name + "' " + shapeString(e.shape));
      continue;
    }
    if (t->shape != e.shape) {
      problems.push_back("tensor '" + e.name + "' has shape " + shapeString(t->shape) + ", expected " +
                         shapeString(e.shape));
      continue;
    }
    if (t->data.size() != elementCount(t->shape)) {
      problems.push_back("tensor '" + e.name + "' holds " + std::to_string(t->data.size()) + " values for shape " +
                         shapeString(t->shape));
      continue;
    }
    for (float v : t->data)
      if (!std::isfinite(v)) {
        problems.push_back("tensor '" + e.name + "' holds a non-finite value");
        break;
      }
    if (e.name.size() > 4 && e.name.compare(e.name.size() - 4, 4, "_std") == 0)
      for (float v : t->data)
        if (!(v > 0.0f)) {
          problems.push_back("tensor '" + e.name + "' holds a standard deviation <= 0");
          break;
        }
  }
  for (const auto& t : w.tensors)
    if (!byName.count(t.name)) problems.push_back("unexpected tensor '" + t.name + "' " + shapeString(t.shape));
  if (problems.empty()) return;
  std::string msg = source + ": tensors do not match the configuration:";
  for (const auto& p : problems) msg += "\n  " + p;
  throw std::runtime_error(msg);
}
}  // namespace

void validateGptTensors(const WeightsFile& w, const std::string& source) {
  if (w.kind == ModelKind::kFfnn) throw std::runtime_error(source + ": holds an FFNN, not a GPT model");
  validateAgainst(w, expectedTensors(w), source);
}

void validateFfnnTensors(const WeightsFile& w, const std::string& source) {
  if (w.kind != ModelKind::kFfnn) throw std::runtime_error(source + ": holds a GPT model, not an FFNN");
  validateAgainst(w, expectedFfnnTensors(w.ffnn), source);
}

void validateTensors(const WeightsFile& w, const std::string& source) {
  if (w.kind == ModelKind::kFfnn)
    validateFfnnTensors(w, source);
  else
    validateGptTensors(w, source);
}

// ---- writing ----
namespace {
// Little-endian encoding independent of the host byte order.
void putU32(std::string& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
}
void putI32(std::string& b, int32_t v) { putU32(b, static_cast<uint32_t>(v)); }
void putF32(std::string& b, float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  putU32(b, v);
}

std::vector<int32_t> configFields(const WeightsFile& w) {
  if (w.kind == ModelKind::kFfnn) return {w.ffnn.input_dim, w.ffnn.hidden, w.ffnn.hidden_layers, w.ffnn.output_dim};
  return {w.gpt.block_size, w.gpt.n_layer, w.gpt.n_head, w.gpt.n_embd, w.gpt.token_dim, w.gpt.output_dim};
}
}  // namespace

void writeWeights(const std::string& path, const WeightsFile& w) {
  const auto kind = static_cast<uint32_t>(w.kind);
  if (kind > 2) throw std::runtime_error(path + ": cannot write unknown model kind " + std::to_string(kind));
  try {
    if (w.kind == ModelKind::kFfnn) {
      validateConfig(w.ffnn);
    } else {
      validateConfig(w.gpt);
      if (gptKind(w.gpt) != w.kind)
        throw std::invalid_argument("gpt.positions does not match the kind (window = learned, stream = ALiBi)");
    }
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": cannot write an invalid configuration: " + e.what());
  }
  std::string b;
  b.append(kWeightsMagic, 8);
  putU32(b, kWeightsVersion);
  putU32(b, kind);
  for (int32_t v : configFields(w)) putI32(b, v);
  putU32(b, static_cast<uint32_t>(w.tensors.size()));
  for (const auto& t : w.tensors) {
    if (t.data.size() != elementCount(t.shape))
      throw std::runtime_error(path + ": tensor '" + t.name + "' holds " + std::to_string(t.data.size()) +
                               " values for shape " + shapeString(t.shape));
    putU32(b, static_cast<uint32_t>(t.name.size()));
    b.append(t.name);
    putU32(b, static_cast<uint32_t>(t.shape.size()));
    for (uint32_t d : t.shape) putU32(b, d);
    for (float f : t.data) putF32(b, f);
  }
  putU32(b, crc32Update(0, b.data(), b.size()));

  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot open " + tmp + " for writing");
    out.write(b.data(), static_cast<std::streamsize>(b.size()));
    out.flush();
    if (!out) throw std::runtime_error(path + ": write to " + tmp + " failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename " + tmp + " to it");
  }
}

// ---- reading ----
namespace {
class Reader {
 public:
  Reader(const std::string& path, const std::string& bytes, std::size_t end) : path_(path), b_(bytes), end_(end) {}
  void need(std::size_t n, const char* what) const {
    if (n > end_ - pos_)
      throw std::runtime_error(path_ + ": truncated or corrupted weights file: " + std::string(what) + " needs " +
                               std::to_string(n) + " bytes at offset " + std::to_string(pos_) + " but only " +
                               std::to_string(end_ - pos_) + " remain before the CRC (file size " +
                               std::to_string(b_.size()) + ")");
  }
  uint32_t u32(const char* what) {
    need(4, what);
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(static_cast<unsigned char>(b_[pos_ + i])) << (8 * i);
    pos_ += 4;
    return v;
  }
  std::string bytes(std::size_t n, const char* what) {
    need(n, what);
    std::string s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  void floats(std::vector<float>& out, std::size_t n, const char* what) {
    if (n > (end_ - pos_) / 4) need(n * 4, what);
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const uint32_t v = u32(what);
      std::memcpy(&out[i], &v, 4);
    }
  }
  std::size_t pos() const { return pos_; }

 private:
  const std::string& path_;
  const std::string& b_;
  std::size_t end_;
  std::size_t pos_ = 0;
};
}  // namespace

WeightsFile readWeights(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open weights file (missing or unreadable)");
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(path + ": read error");

  if (b.size() < 8 || std::memcmp(b.data(), kWeightsMagic, 8) != 0)
    throw std::runtime_error(path + ": not a kt_inverse weights file (bad magic, expected \"KTWEIGHT\")");
  const std::size_t header = 8 + 4 + 4;
  if (b.size() < header + 4)
    throw std::runtime_error(path + ": truncated weights file (" + std::to_string(b.size()) + " bytes)");
  Reader r(path, b, b.size() - 4);
  r.bytes(8, "magic");
  const uint32_t version = r.u32("version");
  if (version != kWeightsVersion)
    throw std::runtime_error(path + ": unsupported weights file version " + std::to_string(version) +
                             " (this reader supports version " + std::to_string(kWeightsVersion) + ")");
  // The CRC covers everything before it: check it before trusting any size field.
  uint32_t stored = 0;
  for (int i = 0; i < 4; ++i)
    stored |= static_cast<uint32_t>(static_cast<unsigned char>(b[b.size() - 4 + i])) << (8 * i);
  const uint32_t computed = crc32Update(0, b.data(), b.size() - 4);
  if (stored != computed) {
    std::ostringstream m;
    m << path << ": corrupted or truncated weights file (CRC-32 mismatch: stored 0x" << std::hex << stored
      << ", computed 0x" << computed << ", file size " << std::dec << b.size() << " bytes)";
    throw std::runtime_error(m.str());
  }

  WeightsFile w;
  const uint32_t kind = r.u32("kind");
  if (kind > 2) throw std::runtime_error(path + ": unknown model kind " + std::to_string(kind));
  w.kind = static_cast<ModelKind>(kind);
  auto i32 = [&r](const char* what) { return static_cast<int32_t>(r.u32(what)); };
  try {
    if (w.kind == ModelKind::kFfnn) {
      w.ffnn.input_dim = i32("config");
      w.ffnn.hidden = i32("config");
      w.ffnn.hidden_layers = i32("config");
      w.ffnn.output_dim = i32("config");
      validateConfig(w.ffnn);
    } else {
      w.gpt.block_size = i32("config");
      w.gpt.n_layer = i32("config");
      w.gpt.n_head = i32("config");
      w.gpt.n_embd = i32("config");
      w.gpt.token_dim = i32("config");
      w.gpt.output_dim = i32("config");
      w.gpt.positions = w.kind == ModelKind::kGptWindow ? GptConfig::Positions::kLearned : GptConfig::Positions::kAlibi;
      validateConfig(w.gpt);
    }
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": invalid configuration: " + e.what());
  }
  const uint32_t count = r.u32("tensor count");
  for (uint32_t k = 0; k < count; ++k) {
    NamedTensor t;
    const uint32_t len = r.u32("tensor name length");
    t.name = r.bytes(len, "tensor name");
    const uint32_t ndim = r.u32("tensor ndim");
    if (ndim > 8) throw std::runtime_error(path + ": tensor '" + t.name + "' has " + std::to_string(ndim) + " dims");
    std::size_t n = 1;
    for (uint32_t i = 0; i < ndim; ++i) {
      t.shape.push_back(r.u32("tensor dims"));
      n *= t.shape.back();
      if (n > b.size()) r.need(n, "tensor data");
    }
    r.floats(t.data, n, "tensor data");
    w.tensors.push_back(std::move(t));
  }
  if (r.pos() != b.size() - 4)
    throw std::runtime_error(path + ": " + std::to_string(b.size() - 4 - r.pos()) +
                             " unexpected bytes after the last tensor");
  return w;
}

}  // namespace kt_inverse
