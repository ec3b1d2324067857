#include "kt_inverse/weights_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>
#include <stdexcept>

#include "kt_common/output_file.hpp"

#include <zlib.h>

namespace kt_inverse {

uint32_t crc32Update(uint32_t crc, const void* data, std::size_t n) {
  return static_cast<uint32_t>(crc32_z(crc, static_cast<const Bytef*>(data), n));  // zlib's CRC-32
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
        if (!(v > 0.0f) || !std::isfinite(1.0f / v)) {  // the runtimes divide by it
          problems.push_back("tensor '" + e.name + "' holds a standard deviation <= 0 or too small to invert");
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

// What a path that is not a regular file is, for messages.
std::string fileType(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::vector<int32_t> configFields(const WeightsFile& w) {
  if (w.kind == ModelKind::kFfnn) return {w.ffnn.input_dim, w.ffnn.hidden, w.ffnn.hidden_layers, w.ffnn.output_dim};
  return {w.gpt.block_size, w.gpt.n_layer, w.gpt.n_head, w.gpt.n_embd, w.gpt.token_dim, w.gpt.output_dim};
}

// Why a metadata key or value cannot be stored, or "" when it can (MetadataLimits).
std::string metadataProblem(const std::string& key, std::size_t value_length) {
  if (key.empty()) return "an empty metadata key";
  if (key.size() > MetadataLimits::kKeyLength)
    return "a metadata key of " + std::to_string(key.size()) + " bytes (at most " +
           std::to_string(MetadataLimits::kKeyLength) + ")";
  for (char ch : key)  // ASCII, not std::isalnum (the C locale's idea of a letter is the host's)
    if (!(ch >= 'A' && ch <= 'Z') && !(ch >= 'a' && ch <= 'z') && !(ch >= '0' && ch <= '9') && ch != '_' && ch != '.' &&
        ch != '-')
      return "metadata key '" + key + "' holds a character other than A-Z a-z 0-9 _ . -";
  if (value_length > MetadataLimits::kValueLength)
    return "metadata '" + key + "' has a value of " + std::to_string(value_length) + " bytes (at most " +
           std::to_string(MetadataLimits::kValueLength) + ")";
  return "";
}
}  // namespace

std::string encodeWeights(const WeightsFile& w, const std::string& source) {
  const auto kind = static_cast<uint32_t>(w.kind);
  if (kind > 2) throw std::runtime_error(source + ": cannot write unknown model kind " + std::to_string(kind));
  try {
    if (w.kind == ModelKind::kFfnn) {
      validateConfig(w.ffnn);
    } else {
      validateConfig(w.gpt);
      if (gptKind(w.gpt) != w.kind)
        throw std::invalid_argument("gpt.positions does not match the kind (window = learned, stream = ALiBi)");
    }
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(source + ": cannot write an invalid configuration: " + e.what());
  }
  if (w.metadata.size() > MetadataLimits::kEntries)
    throw std::runtime_error(source + ": cannot write " + std::to_string(w.metadata.size()) +
                             " metadata entries (at most " + std::to_string(MetadataLimits::kEntries) + ")");
  for (const auto& [key, value] : w.metadata)
    if (const std::string problem = metadataProblem(key, value.size()); !problem.empty())
      throw std::runtime_error(source + ": cannot write " + problem);
  std::string b;
  b.append(kWeightsMagic, 8);
  putU32(b, kWeightsVersion);
  putU32(b, kind);
  for (int32_t v : configFields(w)) putI32(b, v);
  putU32(b, static_cast<uint32_t>(w.tensors.size()));
  for (const auto& t : w.tensors) {
    if (t.data.size() != elementCount(t.shape))
      throw std::runtime_error(source + ": tensor '" + t.name + "' holds " + std::to_string(t.data.size()) +
                               " values for shape " + shapeString(t.shape));
    putU32(b, static_cast<uint32_t>(t.name.size()));
    b.append(t.name);
    putU32(b, static_cast<uint32_t>(t.shape.size()));
    for (uint32_t d : t.shape) putU32(b, d);
    for (float f : t.data) putF32(b, f);
  }
  putU32(b, static_cast<uint32_t>(w.metadata.size()));
  for (const auto& [key, value] : w.metadata) {  // std::map: ascending byte order, as the format asks
    putU32(b, static_cast<uint32_t>(key.size()));
    b.append(key);
    putU32(b, static_cast<uint32_t>(value.size()));
    b.append(value);
  }
  putU32(b, crc32Update(0, b.data(), b.size()));
  return b;
}

void writeWeights(const std::string& path, const WeightsFile& w) {
  kt_common::writeOutputBytes({path, /*force=*/true, {}, /*create_folders=*/false}, encodeWeights(w, path));
}

// ---- reading ----
namespace {
// The expected names are short ("blocks.63.attn.proj.weight"); a longer name is not one of them.
constexpr uint32_t kMaxNameLength = 256;
constexpr uint32_t kMaxDims = 8;

const char* kindName(ModelKind kind) {
  switch (kind) {
    case ModelKind::kGptWindow: return "GPT window";
    case ModelKind::kGptStream: return "GPT stream";
    case ModelKind::kFfnn: return "FFNN";
  }
  return "unknown";
}

// The file, read through a fixed buffer with a running CRC: reading never holds more of it than the caller keeps.
// Opened with O_NONBLOCK so that a FIFO cannot stall the open, and refused unless it is a regular file (a device
// such as /dev/zero never ends, a FIFO may never be written).
class WeightsInput {
 public:
  explicit WeightsInput(const std::string& path) : path_(path), buf_(64 * 1024) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0)
      throw std::runtime_error(path + ": cannot open weights file (missing or unreadable: " + std::strerror(errno) +
                               ")");
    struct stat st {};
    if (::fstat(fd_, &st) != 0) {
      const int err = errno;
      ::close(fd_);
      throw std::runtime_error(path + ": cannot stat weights file: " + std::strerror(err));
    }
    if (!S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw std::runtime_error(path + ": is " + fileType(st.st_mode) + ", not a regular weights file");
    }
    size_ = static_cast<std::size_t>(st.st_size);
  }
  ~WeightsInput() { ::close(fd_); }
  WeightsInput(const WeightsInput&) = delete;
  WeightsInput& operator=(const WeightsInput&) = delete;

  const std::string& path() const { return path_; }
  std::size_t size() const { return size_; }
  std::size_t pos() const { return pos_; }
  uint32_t crc() const { return crc_; }

  /// Back to byte 0, CRC restarted.
  void rewind() {
    if (::lseek(fd_, 0, SEEK_SET) != 0) throw std::runtime_error(path_ + ": cannot seek: " + std::strerror(errno));
    pos_ = 0;
    next_ = have_ = 0;
    crc_ = 0;
  }

  /// Exactly n bytes into dst (the caller keeps n within size()); large reads go straight into dst.
  void read(void* dst, std::size_t n) {
    auto* out = static_cast<char*>(dst);
    while (n > 0) {
      std::size_t k;
      if (next_ < have_) {
        k = std::min(n, have_ - next_);
        std::memcpy(out, buf_.data() + next_, k);
        next_ += k;
      } else if (n >= buf_.size()) {
        k = readSome(out, n);
      } else {
        have_ = readSome(buf_.data(), buf_.size());
        next_ = 0;
        continue;
      }
      crc_ = crc32Update(crc_, out, k);
      out += k;
      n -= k;
      pos_ += k;
    }
  }

 private:
  std::size_t readSome(char* dst, std::size_t n) {
    for (;;) {
      const ssize_t got = ::read(fd_, dst, n);
      if (got > 0) return static_cast<std::size_t>(got);
      if (got < 0 && errno == EINTR) continue;
      if (got < 0) throw std::runtime_error(path_ + ": read error: " + std::strerror(errno));
      throw std::runtime_error(path_ + ": the file ended at byte " + std::to_string(pos_) + " of " +
                               std::to_string(size_) + " (changed while being read)");
    }
  }

  std::string path_;
  int fd_ = -1;
  std::size_t size_ = 0, pos_ = 0;
  std::vector<char> buf_;
  std::size_t next_ = 0, have_ = 0;
  uint32_t crc_ = 0;
};

// Fields of the file in order, each checked against the bytes left before the CRC before it is read (and before
// anything is sized from it).
class Parser {
 public:
  explicit Parser(WeightsInput& in) : in_(in), end_(in.size() - 4) {}
  std::size_t left() const { return end_ - in_.pos(); }
  void need(std::size_t n, const std::string& what) const {
    if (n > left())
      throw std::runtime_error(in_.path() + ": truncated or corrupted weights file: " + what + " needs " +
                               std::to_string(n) + " bytes at offset " + std::to_string(in_.pos()) + " but only " +
                               std::to_string(left()) + " remain before the CRC (file size " +
                               std::to_string(in_.size()) + ")");
  }
  uint32_t u32(const std::string& what) {
    need(4, what);
    unsigned char b[4];
    in_.read(b, 4);
    return decodeU32(b);
  }
  std::string bytes(std::size_t n, const std::string& what) {
    need(n, what);
    std::string s(n, '\0');
    in_.read(s.data(), n);
    return s;
  }
  // n little-endian floats, decoded in place (independent of the host byte order).
  void floats(std::vector<float>& out, std::size_t n, const std::string& what) {
    if (n > left() / 4) need(n * 4, what);  // n * 4 cannot overflow once n <= left() / 4
    out.resize(n);
    in_.read(out.data(), 4 * n);
    auto* p = reinterpret_cast<unsigned char*>(out.data());
    for (std::size_t i = 0; i < n; ++i) {
      const uint32_t v = decodeU32(p + 4 * i);
      std::memcpy(p + 4 * i, &v, 4);
    }
  }
  static uint32_t decodeU32(const unsigned char* b) {
    return static_cast<uint32_t>(b[0]) | static_cast<uint32_t>(b[1]) << 8 | static_cast<uint32_t>(b[2]) << 16 |
           static_cast<uint32_t>(b[3]) << 24;
  }

 private:
  WeightsInput& in_;
  std::size_t end_;
};

// Magic, version, kind and configuration (bounded by validateConfig); what every later size is derived from.
WeightsFile readHeader(Parser& r, const std::string& path) {
  WeightsFile w;
  w.version = r.u32("version");
  if (w.version < kWeightsOldestVersion || w.version > kWeightsVersion)
    throw std::runtime_error(path + ": unsupported weights file version " + std::to_string(w.version) +
                             " (this reader supports versions " + std::to_string(kWeightsOldestVersion) + " to " +
                             std::to_string(kWeightsVersion) + ")");
  const uint32_t kind = r.u32("kind");
  if (kind > 2) throw std::runtime_error(path + ": unknown model kind " + std::to_string(kind));
  w.kind = static_cast<ModelKind>(kind);
  auto i32 = [&r](const char* what) { return static_cast<int32_t>(r.u32(what)); };
  try {
    if (w.kind == ModelKind::kFfnn) {
      w.ffnn.input_dim = i32("input_dim");
      w.ffnn.hidden = i32("hidden");
      w.ffnn.hidden_layers = i32("hidden_layers");
      w.ffnn.output_dim = i32("output_dim");
      validateConfig(w.ffnn);
    } else {
      w.gpt.block_size = i32("block_size");
      w.gpt.n_layer = i32("n_layer");
      w.gpt.n_head = i32("n_head");
      w.gpt.n_embd = i32("n_embd");
      w.gpt.token_dim = i32("token_dim");
      w.gpt.output_dim = i32("output_dim");
      w.gpt.positions = w.kind == ModelKind::kGptWindow ? GptConfig::Positions::kLearned : GptConfig::Positions::kAlibi;
      validateConfig(w.gpt);
    }
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": invalid configuration: " + e.what());
  }
  return w;
}

// The largest metadata section (version 2) within MetadataLimits: about 2 MiB.
constexpr std::size_t kMaxMetadataBytes =
    4 + std::size_t{MetadataLimits::kEntries} * (4 + MetadataLimits::kKeyLength + 4 + MetadataLimits::kValueLength);

// The size in bytes of the largest valid file holding exactly `expected` (and, from version 2, the largest
// metadata section).
std::size_t maxFileSizeOf(const WeightsFile& w, const std::vector<TensorSpec>& expected) {
  std::size_t n = 8 + 4 + 4 + 4 * configFields(w).size() + 4 + 4;
  for (const auto& e : expected) n += 4 + e.name.size() + 4 + 4 * e.shape.size() + 4 * elementCount(e.shape);
  return w.version >= 2 ? n + kMaxMetadataBytes : n;
}

// The metadata section, each length checked against its limit and the bytes left before it is read.
std::map<std::string, std::string> readMetadata(Parser& r, const std::string& path) {
  const uint32_t count = r.u32("metadata entry count");
  if (count > MetadataLimits::kEntries)
    throw std::runtime_error(path + ": holds " + std::to_string(count) + " metadata entries (at most " +
                             std::to_string(MetadataLimits::kEntries) + ")");
  std::map<std::string, std::string> metadata;
  for (uint32_t k = 0; k < count; ++k) {
    const uint32_t key_length = r.u32("metadata key length");
    if (key_length == 0 || key_length > MetadataLimits::kKeyLength)
      throw std::runtime_error(path + ": metadata entry " + std::to_string(k) + " has a key of " +
                               std::to_string(key_length) + " bytes (1 to " +
                               std::to_string(MetadataLimits::kKeyLength) + ")");
    std::string key = r.bytes(key_length, "metadata key");
    const uint32_t value_length = r.u32("metadata '" + key + "' value length");
    if (const std::string problem = metadataProblem(key, value_length); !problem.empty())
      throw std::runtime_error(path + ": " + problem);
    if (metadata.count(key)) throw std::runtime_error(path + ": metadata key '" + key + "' appears twice");
    metadata[key] = r.bytes(value_length, "metadata '" + key + "' value");
  }
  return metadata;
}
}  // namespace

WeightsFile readWeights(const std::string& path) {
  WeightsInput in(path);
  const std::size_t size = in.size();
  {
    char magic[8] = {};
    in.read(magic, std::min<std::size_t>(size, 8));
    if (size < 8 || std::memcmp(magic, kWeightsMagic, 8) != 0)
      throw std::runtime_error(path + ": not a kt_inverse weights file (bad magic, expected \"KTWEIGHT\")");
  }
  if (size < 8 + 4 + 4 + 4)
    throw std::runtime_error(path + ": truncated weights file (" + std::to_string(size) + " bytes)");
  Parser r(in);
  WeightsFile header = readHeader(r, path);
  // A bounded configuration gives a bounded list of tensors and a file size no valid file exceeds: a larger file
  // is refused before its bytes are read.
  const std::vector<TensorSpec> expected = expectedTensors(header);
  const std::size_t complete = maxFileSizeOf(header, expected);
  if (size > complete)
    throw std::runtime_error(path +
                             ": corrupted, or not a model of its configuration: " + std::to_string(size - complete) +
                             " unexpected bytes (the file has " + std::to_string(size) + ", a complete " +
                             std::string(kindName(header.kind)) + " model of this configuration " +
                             (header.version >= 2 ? "at most " : "") + std::to_string(complete) + ")");

  // The CRC covers everything before it: check it (reading the file once, in constant memory) before trusting
  // any size field of the tensors.
  in.rewind();
  for (std::vector<char> chunk(64 * 1024); in.pos() < size - 4;)
    in.read(chunk.data(), std::min(chunk.size(), size - 4 - in.pos()));
  const uint32_t computed = in.crc();
  unsigned char tail[4];
  in.read(tail, 4);
  const uint32_t stored = Parser::decodeU32(tail);
  if (stored != computed) {
    std::ostringstream m;
    m << path << ": corrupted or truncated weights file (CRC-32 mismatch: stored 0x" << std::hex << stored
      << ", computed 0x" << computed << ", file size " << std::dec << size << " bytes)";
    throw std::runtime_error(m.str());
  }

  in.rewind();
  r.bytes(8, "magic");
  WeightsFile w = readHeader(r, path);
  const uint32_t count = r.u32("tensor count");
  if (count > expected.size())
    throw std::runtime_error(path + ": holds " + std::to_string(count) + " tensors, a " + kindName(w.kind) +
                             " model of this configuration has " + std::to_string(expected.size()));
  w.tensors.reserve(count);
  for (uint32_t k = 0; k < count; ++k) {
    NamedTensor t;
    const uint32_t len = r.u32("tensor name length");
    if (len > kMaxNameLength)
      throw std::runtime_error(path + ": tensor " + std::to_string(k) + " has a name of " + std::to_string(len) +
                               " bytes (at most " + std::to_string(kMaxNameLength) + ")");
    t.name = r.bytes(len, "tensor name");
    const uint32_t ndim = r.u32("tensor ndim");
    if (ndim > kMaxDims)
      throw std::runtime_error(path + ": tensor '" + t.name + "' has " + std::to_string(ndim) + " dims (at most " +
                               std::to_string(kMaxDims) + ")");
    for (uint32_t i = 0; i < ndim; ++i) t.shape.push_back(r.u32("tensor dims"));
    // The element count, saturated: any count beyond the floats left cannot be read anyway.
    const std::size_t fit = r.left() / 4;
    std::size_t n = 1;
    for (uint32_t d : t.shape) n = d != 0 && n > fit / d ? fit + 1 : n * d;
    if (n > fit)
      throw std::runtime_error(path + ": truncated or corrupted weights file: tensor '" + t.name + "' of shape " +
                               shapeString(t.shape) + " needs more than the " + std::to_string(r.left()) +
                               " bytes left before the CRC");
    r.floats(t.data, n, "tensor '" + t.name + "' data");
    w.tensors.push_back(std::move(t));
  }
  if (w.version >= 2) w.metadata = readMetadata(r, path);
  if (r.left() != 0)
    throw std::runtime_error(path + ": " + std::to_string(r.left()) + " unexpected bytes after the last " +
                             (w.version >= 2 ? "metadata entry" : "tensor"));
  if (in.crc() != stored) throw std::runtime_error(path + ": the file changed while being read");
  return w;
}

}  // namespace kt_inverse
