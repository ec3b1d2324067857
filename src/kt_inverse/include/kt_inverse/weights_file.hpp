// The kt_inverse weights file: what kt_train exports and the Eigen runtime reads (no libtorch needed to read it).
// Full description: docs/kt_weights_format.md. Summary (all little-endian):
//
//   char[8]  magic "KTWEIGHT"
//   uint32   version (2; version 1 files, which have no metadata section, still load)
//   uint32   kind: 0 GPT window (learned positions), 1 GPT stream (ALiBi), 2 FFNN
//   int32[]  configuration, by kind:
//              GPT (kind 0, 1): block_size, n_layer, n_head, n_embd, token_dim, output_dim   (6 values)
//              FFNN (kind 2):   input_dim, hidden, hidden_layers, output_dim                  (4 values)
//   uint32   tensor count
//   per tensor: uint32 name length, name bytes (UTF-8, no terminator), uint32 ndim, uint32 dims[ndim],
//               float32 data[prod(dims)] row-major (C order, as torch's contiguous tensors)
//   version 2 only, the metadata: uint32 entry count, per entry: uint32 key length, key bytes, uint32 value
//               length, value bytes (keys unique, written in ascending byte order; MetadataLimits)
//   uint32   CRC-32 (zlib/IEEE polynomial 0xEDB88320, init and xorout 0xFFFFFFFF) of every byte before it
//
// Tensor names and shapes are those of expectedTensors() (PyTorch state_dict names of the module of
// model_config.hpp plus the normalisation "norm.*"); readWeights() checks the container, validateTensors() checks
// the tensors against the configuration (missing, extra, mis-shaped tensors, non-finite values, std <= 0).
// The metadata are text the runtimes do not need: what the model was trained for and from (key "limb": the limb
// file, kt_cosserat_sim/limb_file.hpp's toLimbYaml text; the keys kt_train writes are in the format document).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "kt_inverse/model_config.hpp"

namespace kt_inverse {

constexpr char kWeightsMagic[8] = {'K', 'T', 'W', 'E', 'I', 'G', 'H', 'T'};
constexpr uint32_t kWeightsVersion = 2;        ///< what writeWeights writes
constexpr uint32_t kWeightsOldestVersion = 1;  ///< readWeights reads kWeightsOldestVersion .. kWeightsVersion

/// Bounds of the metadata section (inclusive), checked by the writer and, against the bytes left, by the reader.
/// A key is 1 .. kKeyLength bytes of [A-Za-z0-9_.-]; a value any bytes (text by convention), possibly empty.
struct MetadataLimits {
  static constexpr uint32_t kEntries = 32;
  static constexpr uint32_t kKeyLength = 64;
  static constexpr uint32_t kValueLength = 64 * 1024;  ///< a limb file's YAML is about 2 KiB
};

/// The metadata key of the limb the model was trained for (toLimbYaml text, kt_cosserat_sim/limb_file.hpp).
constexpr char kLimbMetadataKey[] = "limb";

struct NamedTensor {
  std::string name;
  std::vector<uint32_t> shape;
  std::vector<float> data;  ///< row-major, prod(shape) values
};

struct WeightsFile {
  ModelKind kind = ModelKind::kGptWindow;
  GptConfig gpt;    ///< used for kinds kGptWindow / kGptStream (gpt.positions follows the kind)
  FfnnConfig ffnn;  ///< used for kind kFfnn
  std::vector<NamedTensor> tensors;
  /// Key -> value text (docs/kt_weights_format.md, "Metadata"); empty for a version 1 file.
  std::map<std::string, std::string> metadata;
  /// The format version readWeights found (1 or 2); writeWeights ignores it and writes kWeightsVersion.
  uint32_t version = kWeightsVersion;

  /// The tensor called `name`, or nullptr.
  const NamedTensor* find(const std::string& name) const;
};

/// An expected tensor: name and shape.
struct TensorSpec {
  std::string name;
  std::vector<uint32_t> shape;
};

/// Every tensor a GPT weights file of this configuration holds, in file order:
///   tok_emb.weight [d, token_dim], tok_emb.bias [d], pos_emb [block_size, d] (kLearned only), then per block i:
///   blocks.i.ln1.weight [d], blocks.i.ln1.bias [d], blocks.i.attn.qkv.weight [3d, d], blocks.i.attn.qkv.bias [3d],
///   blocks.i.attn.proj.weight [d, d], blocks.i.attn.proj.bias [d], blocks.i.ln2.weight [d], blocks.i.ln2.bias [d],
///   blocks.i.mlp.fc.weight [4d, d], blocks.i.mlp.fc.bias [4d], blocks.i.mlp.proj.weight [d, 4d],
///   blocks.i.mlp.proj.bias [d]; then ln_f.weight [d], ln_f.bias [d], head.weight [output_dim, d],
///   head.bias [output_dim], norm.input_mean [token_dim - output_dim], norm.input_std [token_dim - output_dim],
///   norm.output_mean [output_dim], norm.output_std [output_dim].
std::vector<TensorSpec> expectedGptTensors(const GptConfig& c);

/// FFNN: fc.0.weight [hidden, input_dim], fc.0.bias [hidden], fc.k.weight [hidden, hidden], fc.k.bias [hidden]
/// (k = 1 .. hidden_layers-1), fc.<hidden_layers>.weight [output_dim, hidden], fc.<hidden_layers>.bias [output_dim],
/// norm.input_mean [input_dim], norm.input_std [input_dim], norm.output_mean [output_dim],
/// norm.output_std [output_dim].
std::vector<TensorSpec> expectedFfnnTensors(const FfnnConfig& c);

/// expectedGptTensors or expectedFfnnTensors by w.kind.
std::vector<TensorSpec> expectedTensors(const WeightsFile& w);

/// Check w.tensors against the configuration: every expected tensor present once with its shape and prod(shape)
/// values, no extra tensors, finite values, every norm.*_std > 0. Throws std::runtime_error "<source>: ..." listing
/// each problem (missing / extra / mis-shaped names, with expected and found shapes).
void validateGptTensors(const WeightsFile& w, const std::string& source);
void validateFfnnTensors(const WeightsFile& w, const std::string& source);
void validateTensors(const WeightsFile& w, const std::string& source);  ///< by w.kind

/// Write `w` to `path` as version kWeightsVersion, replacing a regular file there, through kt_cosserat_sim's safe
/// writer (tools/output_file.hpp: a temporary file of a unique name in path's folder, synced, renamed when complete;
/// a path that is a device, a FIFO, a directory or a symbolic link is refused and left as it is). Checks the container
/// only (config valid, gpt positions match the kind, data size = prod(shape), metadata within MetadataLimits); throws
/// std::runtime_error naming the file on any failure. A tool that must also refuse its inputs or an existing file
/// writes encodeWeights() with that writer itself (kt_train, kt_weights_info).
void writeWeights(const std::string& path, const WeightsFile& w);

/// Read and check a weights file: throws std::runtime_error "<path>: ..." for a missing/unreadable file, a path that
/// is not a regular file (refused without blocking: /dev/zero, a FIFO, a directory), bad magic, unsupported
/// version, unknown kind, invalid configuration (the field and its limits, ConfigLimits), truncated file, CRC
/// mismatch (corrupted), sizes beyond the bytes left, metadata beyond MetadataLimits (an empty, over-long, invalid
/// or repeated key, an over-long value, too many entries), trailing bytes. Every size is checked against the bytes left
/// before anything is allocated for it: a refused file costs at most its size in memory plus a constant.
/// Does not check tensor names/shapes (validateTensors does; the runtimes call it).
WeightsFile readWeights(const std::string& path);

/// The bytes writeWeights writes for `w` (the same checks; errors name `source`).
std::string encodeWeights(const WeightsFile& w, const std::string& source);

/// CRC-32: zlib's crc32_z (crc32Update(0, data, n) is crc32(0, data, n)); chain by passing the previous value.
uint32_t crc32Update(uint32_t crc, const void* data, std::size_t n);

}  // namespace kt_inverse
