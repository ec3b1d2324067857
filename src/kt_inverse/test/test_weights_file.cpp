// Weights file: CRC, round trip (with metadata, version 2), version 1 files, and the loader's rejection of broken
// and hostile files (bounded configuration and metadata, sizes beyond the file, non-regular files), with messages
// naming the file and the field.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "kt_inverse/weights_file.hpp"

using namespace kt_inverse;

namespace {

GptConfig smallGpt(GptConfig::Positions p) {
  GptConfig c;
  c.block_size = 6;
  c.n_layer = 2;
  c.n_head = 4;
  c.n_embd = 32;
  c.positions = p;
  return c;
}

WeightsFile randomFile(ModelKind kind, unsigned seed) {
  WeightsFile w;
  w.kind = kind;
  w.gpt = smallGpt(kind == ModelKind::kGptWindow ? GptConfig::Positions::kLearned : GptConfig::Positions::kAlibi);
  w.ffnn.hidden = 16;
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 0.2f);
  for (const auto& s : expectedTensors(w)) {
    NamedTensor t{s.name, s.shape, {}};
    std::size_t count = 1;
    for (auto d : s.shape) count *= d;
    for (std::size_t i = 0; i < count; ++i) t.data.push_back(s.name.find("_std") != std::string::npos ? 1.5f : n(rng));
    w.tensors.push_back(std::move(t));
  }
  return w;
}

std::string tempPath(const std::string& name) { return ::testing::TempDir() + "kt_weights_" + name + ".ktw"; }

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void dump(const std::string& p, const std::string& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
}

// The message of readWeights' exception (fails the test if it does not throw).
std::string readError(const std::string& path) {
  try {
    readWeights(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "readWeights(" << path << ") did not throw";
  return "";
}
std::string validateError(const WeightsFile& w, const std::string& path) {
  try {
    validateTensors(w, path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "validateTensors did not throw";
  return "";
}

}  // namespace

TEST(Crc32, MatchesZlib) {
  const char* s = "123456789";
  EXPECT_EQ(crc32Update(0, s, 9), 0xCBF43926u);
  EXPECT_EQ(crc32Update(crc32Update(0, s, 4), s + 4, 5), 0xCBF43926u);
  EXPECT_EQ(crc32Update(0, s, 0), 0u);
}

TEST(WeightsFile, RoundTripEveryKind) {
  for (auto kind : {ModelKind::kGptWindow, ModelKind::kGptStream, ModelKind::kFfnn}) {
    WeightsFile w = randomFile(kind, 7);
    w.metadata = {{kLimbMetadataKey, "geometry:\n  length: 0.6\n"}, {"created_by", "test"}, {"empty", ""}};
    const std::string p = tempPath("roundtrip" + std::to_string(static_cast<int>(kind)));
    writeWeights(p, w);
    const WeightsFile r = readWeights(p);
    EXPECT_EQ(r.kind, kind);
    EXPECT_EQ(r.version, 2u);
    EXPECT_EQ(r.metadata, w.metadata);
    EXPECT_NO_THROW(validateTensors(r, p));
    if (kind != ModelKind::kFfnn) {
      EXPECT_EQ(r.gpt.block_size, 6);
      EXPECT_EQ(r.gpt.n_layer, 2);
      EXPECT_EQ(r.gpt.n_head, 4);
      EXPECT_EQ(r.gpt.n_embd, 32);
      EXPECT_EQ(r.gpt.token_dim, 14);
      EXPECT_EQ(r.gpt.output_dim, 4);
      EXPECT_EQ(r.gpt.positions, w.gpt.positions);
    } else {
      EXPECT_EQ(r.ffnn.hidden, 16);
      EXPECT_EQ(r.ffnn.hidden_layers, 2);
    }
    ASSERT_EQ(r.tensors.size(), w.tensors.size());
    for (std::size_t i = 0; i < w.tensors.size(); ++i) {
      EXPECT_EQ(r.tensors[i].name, w.tensors[i].name);
      EXPECT_EQ(r.tensors[i].shape, w.tensors[i].shape);
      EXPECT_EQ(r.tensors[i].data, w.tensors[i].data);  // bit-exact
    }
    std::remove(p.c_str());
  }
}

TEST(WeightsFile, ExpectedLayoutOfThePaperModel) {
  GptConfig c;  // paper: 12 x 128 x 8, window 25
  std::size_t params = 0;
  const auto specs = expectedGptTensors(c);
  for (const auto& s : specs) {
    std::size_t n = 1;
    for (auto d : s.shape) n *= d;
    if (s.name.rfind("norm.", 0) != 0) params += n;
  }
  EXPECT_EQ(specs.front().name, "tok_emb.weight");
  EXPECT_EQ(specs[2].name, "pos_emb");
  EXPECT_EQ(specs[2].shape, (std::vector<uint32_t>{25, 128}));
  EXPECT_EQ(params, 2385156u);  // the paper's scale: about 2.39 M parameters
  c.positions = GptConfig::Positions::kAlibi;
  for (const auto& s : expectedGptTensors(c)) EXPECT_NE(s.name, "pos_emb");
}

TEST(WeightsFile, RejectsMissingFile) {
  const std::string p = tempPath("does_not_exist");
  const std::string m = readError(p);
  EXPECT_NE(m.find(p), std::string::npos) << m;
  EXPECT_NE(m.find("missing"), std::string::npos) << m;
}

class BrokenFile : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = tempPath(::testing::UnitTest::GetInstance()->current_test_info()->name());
    writeWeights(path_, randomFile(ModelKind::kGptWindow, 3));
    bytes_ = slurp(path_);
    ASSERT_GT(bytes_.size(), 100u);
  }
  void TearDown() override { std::remove(path_.c_str()); }
  void expectError(const std::string& what) {
    dump(path_, bytes_);
    const std::string m = readError(path_);
    EXPECT_NE(m.find(path_), std::string::npos) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
  }
  std::string path_, bytes_;
};

TEST_F(BrokenFile, Truncated) {
  bytes_.resize(bytes_.size() / 2);
  expectError("truncated");
  bytes_.resize(10);
  expectError("truncated");
}

TEST_F(BrokenFile, Corrupted) {
  bytes_[bytes_.size() / 2] ^= 0x10;
  expectError("corrupted");
}

TEST_F(BrokenFile, WrongMagic) {
  bytes_[0] = 'X';
  expectError("bad magic");
}

TEST_F(BrokenFile, Empty) {
  bytes_.clear();
  expectError("bad magic");
}

TEST_F(BrokenFile, WrongVersion) {
  bytes_[8] = 3;
  expectError("unsupported weights file version 3 (this reader supports versions 1 to 2)");
  bytes_[8] = 0;
  expectError("unsupported weights file version 0");
}

TEST_F(BrokenFile, TrailingBytesAfterValidCrc) {
  bytes_.resize(bytes_.size() - 4);
  bytes_ += "junk";
  const uint32_t crc = crc32Update(0, bytes_.data(), bytes_.size());
  for (int i = 0; i < 4; ++i) bytes_.push_back(static_cast<char>((crc >> (8 * i)) & 0xFF));
  expectError("unexpected bytes");
}

TEST(WeightsFile, RejectsMissingExtraAndMisShapedTensors) {
  const std::string p = tempPath("layout");
  WeightsFile w = randomFile(ModelKind::kGptStream, 5);
  EXPECT_NO_THROW(validateTensors(w, p));

  WeightsFile missing = w;
  missing.tensors.erase(missing.tensors.begin() + 3);
  const std::string name = w.tensors[3].name;
  writeWeights(p, missing);  // the container itself is fine
  std::string m = validateError(readWeights(p), p);
  EXPECT_NE(m.find(p), std::string::npos) << m;
  EXPECT_NE(m.find("missing tensor '" + name + "'"), std::string::npos) << m;

  WeightsFile shaped = w;
  for (auto& t : shaped.tensors)
    if (t.name == "blocks.1.mlp.fc.weight") t.shape = {32, 128};  // transposed
  m = validateError(shaped, p);
  EXPECT_NE(m.find("'blocks.1.mlp.fc.weight' has shape [32, 128], expected [128, 32]"), std::string::npos) << m;

  WeightsFile extra = w;
  extra.tensors.push_back({"pos_emb", {6, 32}, std::vector<float>(6 * 32, 0.0f)});  // a stream model has none
  m = validateError(extra, p);
  EXPECT_NE(m.find("unexpected tensor 'pos_emb'"), std::string::npos) << m;

  WeightsFile badStd = w;
  for (auto& t : badStd.tensors)
    if (t.name == "norm.output_std") t.data[1] = 0.0f;
  m = validateError(badStd, p);
  EXPECT_NE(m.find("norm.output_std"), std::string::npos) << m;
  std::remove(p.c_str());
}

TEST(WeightsFile, WriterRejectsInconsistentInput) {
  const std::string p = tempPath("writer");
  WeightsFile w = randomFile(ModelKind::kGptWindow, 1);
  w.tensors[0].data.pop_back();
  EXPECT_THROW(writeWeights(p, w), std::runtime_error);
  WeightsFile k = randomFile(ModelKind::kGptWindow, 1);
  k.kind = ModelKind::kGptStream;  // positions say learned
  EXPECT_THROW(writeWeights(p, k), std::runtime_error);
  WeightsFile c = randomFile(ModelKind::kGptWindow, 1);
  c.gpt.n_head = 5;
  EXPECT_THROW(writeWeights(p, c), std::runtime_error);
}

// ---- hostile files: bounded configuration, sizes checked before allocation, non-regular files ----
namespace {

// A file's bytes with the int32/uint32 at `offset` replaced and the CRC recomputed (a valid-looking file).
std::string patched(std::string b, std::size_t offset, uint32_t value) {
  for (int i = 0; i < 4; ++i) b[offset + i] = static_cast<char>((value >> (8 * i)) & 0xFF);
  b.resize(b.size() - 4);
  const uint32_t crc = crc32Update(0, b.data(), b.size());
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((crc >> (8 * i)) & 0xFF));
  return b;
}

// The bytes of a freshly written random file of this kind.
std::string fileBytes(ModelKind kind) {
  const std::string p = tempPath("bytes" + std::to_string(static_cast<int>(kind)));
  writeWeights(p, randomFile(kind, 2));
  const std::string b = slurp(p);
  std::remove(p.c_str());
  return b;
}

// readWeights' message for these bytes, which must name the file and contain every one of `parts`.
void expectRefused(const std::string& bytes, const std::vector<std::string>& parts, const std::string& what) {
  const std::string p = tempPath("hostile");
  dump(p, bytes);
  const std::string m = readError(p);
  EXPECT_NE(m.find(p), std::string::npos) << what << ": " << m;
  for (const auto& part : parts) EXPECT_NE(m.find(part), std::string::npos) << what << ": " << m;
  std::remove(p.c_str());
}

constexpr std::size_t kConfigOffset = 16;  // magic 8, version 4, kind 4

}  // namespace

// Crafted config fields patched with the CRC recomputed.
TEST(HostileFile, HugeConfigurationFieldsAreRefusedByName) {
  const std::string ffnn = fileBytes(ModelKind::kFfnn), stream = fileBytes(ModelKind::kGptStream);
  expectRefused(patched(ffnn, 24, 2147483647u), {"invalid configuration", "hidden_layers", "2147483647"}, "ffnn");
  expectRefused(patched(ffnn, 24, 1000000u), {"hidden_layers", "1000000"}, "ffnn 1e6");
  expectRefused(patched(stream, 16, 1000000u), {"block_size", "1000000"}, "stream block_size");
  expectRefused(patched(stream, 20, 1000000u), {"n_layer", "1000000"}, "stream n_layer");
}

TEST(HostileFile, EveryConfigurationFieldIsBounded) {
  const std::vector<std::pair<std::string, int>> gpt = {
      {"block_size", ConfigLimits::kBlockSize}, {"n_layer", ConfigLimits::kLayers},
      {"n_head", ConfigLimits::kHeads},         {"n_embd", ConfigLimits::kEmbedding},
      {"token_dim", ConfigLimits::kInputDim},   {"output_dim", ConfigLimits::kOutputDim}};
  const std::vector<std::pair<std::string, int>> ffnn = {{"input_dim", ConfigLimits::kInputDim},
                                                         {"hidden", ConfigLimits::kHidden},
                                                         {"hidden_layers", ConfigLimits::kLayers},
                                                         {"output_dim", ConfigLimits::kOutputDim}};
  for (auto kind : {ModelKind::kGptWindow, ModelKind::kGptStream, ModelKind::kFfnn}) {
    const std::string b = fileBytes(kind);
    const auto& fields = kind == ModelKind::kFfnn ? ffnn : gpt;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const auto& [name, limit] = fields[i];
      const std::string range = name + " must be in [1, " + std::to_string(limit) + "]";
      for (int64_t v : {int64_t{0}, int64_t{-1}, int64_t{limit} + 1, int64_t{2147483647}})
        expectRefused(patched(b, kConfigOffset + 4 * i, static_cast<uint32_t>(v)), {range},
                      name + " = " + std::to_string(v));
    }
  }
}

TEST(HostileFile, ConfigurationAtTheLimitsIsValid) {
  FfnnConfig f;
  f.hidden_layers = ConfigLimits::kLayers;
  f.hidden = 4;
  EXPECT_NO_THROW(validateConfig(f));
  EXPECT_EQ(expectedFfnnTensors(f).size(), 2u * (ConfigLimits::kLayers + 1) + 4u);
  f.hidden_layers = ConfigLimits::kLayers + 1;
  EXPECT_THROW(validateConfig(f), std::invalid_argument);
  GptConfig g;
  g.block_size = ConfigLimits::kBlockSize;
  g.n_layer = ConfigLimits::kLayers;
  g.n_head = ConfigLimits::kHeads;
  g.n_embd = ConfigLimits::kEmbedding;
  EXPECT_NO_THROW(validateConfig(g));
  g.n_embd = ConfigLimits::kEmbedding + g.n_head;
  EXPECT_THROW(validateConfig(g), std::invalid_argument);
}

// Size fields past the configuration are checked against the bytes left before anything is sized from them.
TEST(HostileFile, TensorSizesBeyondTheFileAreRefused) {
  const std::string b = fileBytes(ModelKind::kGptWindow);
  const std::size_t count = kConfigOffset + 6 * 4;  // tensor count, then the first tensor
  const std::size_t nameLength = count + 4;
  const std::size_t firstName = nameLength + 4;  // "tok_emb.weight", 14 bytes
  ASSERT_EQ(b.substr(firstName, 14), "tok_emb.weight");
  const std::size_t ndim = firstName + 14, dim0 = ndim + 4;
  expectRefused(patched(b, count, 0xFFFFFFFFu), {"holds 4294967295 tensors"}, "tensor count");
  expectRefused(patched(b, nameLength, 0xFFFFFFFFu), {"name of 4294967295 bytes"}, "name length");
  expectRefused(patched(b, ndim, 1000u), {"1000 dims"}, "ndim");
  expectRefused(patched(b, dim0, 0x7FFFFFFFu), {"tensor 'tok_emb.weight' of shape [2147483647, 14]", "bytes left"},
                "dim");
  // [2^31, 2^31 + ...]: an element count that overflows 64 bits is refused, not wrapped.
  expectRefused(patched(patched(b, dim0, 0xFFFFFFFFu), dim0 + 4, 0xFFFFFFFFu), {"needs more than"}, "dim product");
}

TEST(HostileFile, NonRegularFilesAreRefusedWithoutBlocking) {
  std::string m = readError("/dev/zero");
  EXPECT_NE(m.find("/dev/zero: is a character device"), std::string::npos) << m;
  const std::string dir = ::testing::TempDir();
  m = readError(dir);
  EXPECT_NE(m.find("is a directory"), std::string::npos) << m;
  const std::string fifo = tempPath("fifo");
  std::remove(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  m = readError(fifo);  // no writer: a blocking open would never return
  EXPECT_NE(m.find(fifo + ": is a FIFO"), std::string::npos) << m;
  // Nor does the writer replace one.
  EXPECT_THROW(writeWeights(fifo, randomFile(ModelKind::kFfnn, 1)), std::runtime_error);
  struct stat st {};
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  std::remove(fifo.c_str());
}

TEST(HostileFile, TinyStandardDeviationIsRefused) {
  WeightsFile w = randomFile(ModelKind::kFfnn, 3);
  for (auto& t : w.tensors)
    if (t.name == "norm.input_std") t.data[0] = 1e-45f;  // positive, but 1 / std is inf
  const std::string m = validateError(w, "tiny");
  EXPECT_NE(m.find("'norm.input_std' holds a standard deviation <= 0 or too small to invert"), std::string::npos) << m;
}

// ---- version 1 (no metadata) and the metadata section of version 2 ----
namespace {

void putU32(std::string& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
std::string withCrc(std::string b) {
  const uint32_t crc = crc32Update(0, b.data(), b.size());
  putU32(b, crc);
  return b;
}

// The bytes of `w` with its metadata section replaced by `section` (raw: count, then entries) and a valid CRC.
std::string withMetadataSection(WeightsFile w, const std::string& section) {
  w.metadata.clear();
  std::string b = encodeWeights(w, "test");
  b.resize(b.size() - 8);  // the empty section's count and the CRC
  return withCrc(b + section);
}

// One raw metadata entry.
std::string entry(uint32_t key_length, const std::string& key, uint32_t value_length, const std::string& value) {
  std::string e;
  putU32(e, key_length);
  e += key;
  putU32(e, value_length);
  return e + value;
}
std::string entry(const std::string& key, const std::string& value) {
  return entry(static_cast<uint32_t>(key.size()), key, static_cast<uint32_t>(value.size()), value);
}
std::string section(uint32_t count, const std::string& entries) {
  std::string s;
  putU32(s, count);
  return s + entries;
}

// The version 1 bytes of a version 2 file without metadata: version 1, no section, CRC recomputed.
std::string asVersion1(std::string v2) {
  v2[8] = 1;
  v2.resize(v2.size() - 8);
  return withCrc(v2);
}

WeightsFile readBytes(const std::string& bytes) {
  const std::string p = tempPath("bytes_read");
  dump(p, bytes);
  WeightsFile w = readWeights(p);
  std::remove(p.c_str());
  return w;
}

std::string writeError(const WeightsFile& w) {
  try {
    encodeWeights(w, "out.ktw");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "encodeWeights did not throw";
  return "";
}

}  // namespace

// A file written by the version 1 writer (committed; the fuzz corpus' ffnn_tiny.ktw): it loads with no metadata,
// and the version 2 encoding of what was read differs from it only by the version and the empty section.
TEST(WeightsFileVersion1, CommittedFileStillLoads) {
  const std::string p = std::string(KT_INVERSE_TEST_DATA_DIR) + "/weights_v1_ffnn_tiny.ktw";
  const WeightsFile w = readWeights(p);
  EXPECT_EQ(w.version, 1u);
  EXPECT_TRUE(w.metadata.empty());
  EXPECT_EQ(w.kind, ModelKind::kFfnn);
  EXPECT_EQ(w.ffnn.hidden, 4);
  EXPECT_NO_THROW(validateTensors(w, p));
  EXPECT_EQ(asVersion1(encodeWeights(w, p)), slurp(p));
}

TEST(WeightsFileVersion1, ConvertedFileOfEveryKindLoads) {
  for (auto kind : {ModelKind::kGptWindow, ModelKind::kGptStream, ModelKind::kFfnn}) {
    const WeightsFile w = randomFile(kind, 11);
    const WeightsFile r = readBytes(asVersion1(encodeWeights(w, "v1")));
    EXPECT_EQ(r.version, 1u);
    EXPECT_TRUE(r.metadata.empty());
    ASSERT_EQ(r.tensors.size(), w.tensors.size());
    for (std::size_t i = 0; i < w.tensors.size(); ++i) EXPECT_EQ(r.tensors[i].data, w.tensors[i].data);
  }
  // A version 1 file has no section: one appended (with a valid CRC) is trailing bytes.
  std::string v1 = asVersion1(encodeWeights(randomFile(ModelKind::kFfnn, 1), "v1"));
  v1.resize(v1.size() - 4);
  expectRefused(withCrc(v1 + section(0, "")), {"unexpected bytes"}, "v1 with a section");
}

TEST(WeightsFileMetadata, EntryCountBounds) {
  const WeightsFile w = randomFile(ModelKind::kFfnn, 4);
  EXPECT_TRUE(readBytes(withMetadataSection(w, section(0, ""))).metadata.empty());
  std::string full;
  for (uint32_t k = 0; k < MetadataLimits::kEntries; ++k) full += entry("key" + std::to_string(k), "v");
  EXPECT_EQ(readBytes(withMetadataSection(w, section(MetadataLimits::kEntries, full))).metadata.size(),
            MetadataLimits::kEntries);
  const std::string over = std::to_string(MetadataLimits::kEntries + 1);
  expectRefused(withMetadataSection(w, section(MetadataLimits::kEntries + 1, full + entry("key99", "v"))),
                {"holds " + over + " metadata entries (at most 32)"}, "count limit+1");
  expectRefused(withMetadataSection(w, section(0xFFFFFFFFu, "")), {"holds 4294967295 metadata entries"},
                "count 2^32-1");
  // More entries declared than present: the next length field runs past the end.
  expectRefused(withMetadataSection(w, section(2, entry("a", "v"))), {"metadata key length needs 4 bytes"},
                "count beyond the entries");
}

TEST(WeightsFileMetadata, KeyLengthBounds) {
  const WeightsFile w = randomFile(ModelKind::kFfnn, 4);
  const std::string longest(MetadataLimits::kKeyLength, 'k');
  EXPECT_EQ(readBytes(withMetadataSection(w, section(1, entry(longest, "v")))).metadata.at(longest), "v");
  expectRefused(withMetadataSection(w, section(1, entry(0, "", 1, "v"))), {"has a key of 0 bytes (1 to 64)"}, "key 0");
  expectRefused(withMetadataSection(w, section(1, entry(longest + "k", "v"))), {"has a key of 65 bytes (1 to 64)"},
                "key limit+1");
  expectRefused(withMetadataSection(w, section(1, entry(0xFFFFFFFFu, "", 0, ""))), {"key of 4294967295 bytes"},
                "key 2^32-1");
  expectRefused(withMetadataSection(w, section(1, entry("bad key", "v"))),
                {"metadata key 'bad key' holds a character other than"}, "key character");
  expectRefused(withMetadataSection(w, section(2, entry("limb", "a") + entry("limb", "b"))),
                {"metadata key 'limb' appears twice"}, "repeated key");
}

TEST(WeightsFileMetadata, ValueLengthBounds) {
  const WeightsFile w = randomFile(ModelKind::kFfnn, 4);
  EXPECT_EQ(readBytes(withMetadataSection(w, section(1, entry("k", "")))).metadata.at("k"), "");
  const std::string longest(MetadataLimits::kValueLength, 'v');
  EXPECT_EQ(readBytes(withMetadataSection(w, section(1, entry("k", longest)))).metadata.at("k"), longest);
  expectRefused(withMetadataSection(w, section(1, entry("k", longest + "v"))),
                {"metadata 'k' has a value of 65537 bytes (at most 65536)"}, "value limit+1");
  expectRefused(withMetadataSection(w, section(1, entry(1, "k", 0xFFFFFFFFu, ""))),
                {"metadata 'k' has a value of 4294967295 bytes"}, "value 2^32-1");
  // Within the limit but beyond the bytes left: refused before the value is read (or allocated).
  expectRefused(withMetadataSection(w, section(1, entry(1, "k", 1000, "short"))),
                {"metadata 'k' value needs 1000 bytes", "but only 5 remain"}, "value beyond the file");
}

TEST(WeightsFileMetadata, TruncatedCorruptedAndTrailing) {
  WeightsFile w = randomFile(ModelKind::kFfnn, 4);
  w.metadata = {{kLimbMetadataKey, std::string(300, 'y')}};
  const std::string b = encodeWeights(w, "test");
  // Cut inside the value: the CRC (the last four bytes left) no longer matches.
  expectRefused(b.substr(0, b.size() - 100), {"CRC-32 mismatch"}, "cut in the metadata");
  // Cut inside the value with the CRC made valid again: the value runs past the end.
  std::string cut = b.substr(0, b.size() - 104);
  expectRefused(withCrc(cut), {"metadata 'limb' value needs 300 bytes"}, "cut, CRC fixed");
  std::string flipped = b;
  flipped[flipped.size() - 50] ^= 0x01;
  expectRefused(flipped, {"corrupted", "CRC-32 mismatch"}, "a flipped value byte");
  std::string trailing = b.substr(0, b.size() - 4) + "junk";
  expectRefused(withCrc(trailing), {"4 unexpected bytes after the last metadata entry"}, "trailing");
  // Larger than a complete model with the largest metadata section: refused before a byte of it is parsed.
  std::string huge = b.substr(0, b.size() - 4) + std::string(3 * 1024 * 1024, '\0');
  expectRefused(withCrc(huge), {"corrupted, or not a model of its configuration", "at most"}, "too large");
}

TEST(WeightsFileMetadata, WriterRefusesWhatTheReaderWould) {
  WeightsFile w = randomFile(ModelKind::kFfnn, 4);
  w.metadata = {{"", "v"}};
  EXPECT_NE(writeError(w).find("out.ktw: cannot write an empty metadata key"), std::string::npos);
  w.metadata = {{std::string(MetadataLimits::kKeyLength + 1, 'k'), "v"}};
  EXPECT_NE(writeError(w).find("a metadata key of 65 bytes (at most 64)"), std::string::npos);
  w.metadata = {{"a/b", "v"}};
  EXPECT_NE(writeError(w).find("metadata key 'a/b' holds a character"), std::string::npos);
  w.metadata = {{"k", std::string(MetadataLimits::kValueLength + 1, 'v')}};
  EXPECT_NE(writeError(w).find("metadata 'k' has a value of 65537 bytes"), std::string::npos);
  w.metadata.clear();
  for (uint32_t k = 0; k <= MetadataLimits::kEntries; ++k) w.metadata["key" + std::to_string(k)] = "";
  EXPECT_NE(writeError(w).find("cannot write 33 metadata entries (at most 32)"), std::string::npos);
  // The largest section the limits allow round-trips.
  w.metadata.clear();
  for (uint32_t k = 0; k < MetadataLimits::kEntries; ++k)
    w.metadata[std::string(MetadataLimits::kKeyLength - 2, 'k') + std::to_string(10 + k)] =
        std::string(MetadataLimits::kValueLength, static_cast<char>('a' + k % 26));
  EXPECT_EQ(readBytes(encodeWeights(w, "largest")).metadata, w.metadata);
}
