// kt_weights_info: what a kt_inverse weights file holds (docs/kt_weights_format.md), and stamping one with the limb
// it was trained for.
//
//   kt_weights_info FILE
//   kt_weights_info --set-limb LIMB_FILE IN --out OUT [--force]
//
// The first form prints the format version, kind, configuration, parameter count, whether the tensors match the
// configuration, the CRC and the metadata (the limb as its YAML and its differences from the library's default
// limb). The second writes OUT: IN's tensors and metadata unchanged (byte for byte), the metadata "limb" replaced by
// LIMB_FILE's limb (toLimbYaml) and "limb_source" by where it came from; for models trained before the weights file
// recorded the limb, whose dataset's limb is known. Exit status 0, or 1 with a message on stderr: a usage error, a
// file that cannot be read, tensors that do not match the configuration, a limb that cannot be read.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "kt_common/cli.hpp"
#include "kt_common/output_file.hpp"
#include "kt_cosserat_sim/limb_file.hpp"
#include "kt_inverse/tension_predictor.hpp"
#include "kt_inverse/weights_file.hpp"

namespace {

using namespace kt_inverse;
namespace sim = kt_cosserat_sim;

const char* const kUsage =
    "usage: kt_weights_info FILE\n"
    "       kt_weights_info --set-limb LIMB_FILE IN --out OUT [--force]\n"
    "\n"
    "FILE: prints a kt_inverse weights file's format version, kind, configuration, parameter count, whether its\n"
    "tensors match the configuration, its CRC-32 and its metadata (the limb it was trained for, its differences\n"
    "from the default limb).\n"
    "--set-limb: writes OUT with IN's tensors and metadata and the limb of LIMB_FILE (a limb file,\n"
    "kt_cosserat_sim/docs/limb_file.md) as its \"limb\" metadata. OUT may not be IN or LIMB_FILE.\n"
    "\n"
    "options:\n"
    "  --set-limb LIMB_FILE   stamp IN with this limb\n"
    "  --out OUT              the stamped file (required with --set-limb)\n";

int fail(const std::string& message) {
  std::cerr << "kt_weights_info: " << message << "\n";
  return 1;
}

int usageError(const std::string& message) { return kt_common::cli::usageError(std::cerr, "kt_weights_info", message); }

std::string kindDescription(ModelKind kind) {
  switch (kind) {
    case ModelKind::kGptWindow: return "window (GPT, learned positions in a window: the paper's model)";
    case ModelKind::kGptStream: return "stream (GPT, ALiBi and a banded causal mask: KT-stream)";
    case ModelKind::kFfnn: return "ffnn (the paper's FFNN baseline)";
  }
  return "unknown";
}

std::string configuration(const WeightsFile& w) {
  std::ostringstream o;
  if (w.kind == ModelKind::kFfnn)
    o << "input_dim " << w.ffnn.input_dim << ", hidden " << w.ffnn.hidden << ", hidden_layers " << w.ffnn.hidden_layers
      << ", output_dim " << w.ffnn.output_dim;
  else
    o << "block_size " << w.gpt.block_size << ", n_layer " << w.gpt.n_layer << ", n_head " << w.gpt.n_head
      << ", n_embd " << w.gpt.n_embd << ", token_dim " << w.gpt.token_dim << ", output_dim " << w.gpt.output_dim;
  return o.str();
}

// The stored CRC-32: the file's last four bytes (readWeights has checked them against the content).
uint32_t storedCrc(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(-4, std::ios::end);
  unsigned char b[4] = {};
  in.read(reinterpret_cast<char*>(b), 4);
  if (!in) throw std::runtime_error(path + ": cannot read its CRC-32");
  return static_cast<uint32_t>(b[0]) | static_cast<uint32_t>(b[1]) << 8 | static_cast<uint32_t>(b[2]) << 16 |
         static_cast<uint32_t>(b[3]) << 24;
}

std::string indented(const std::string& text, const std::string& indent) {
  std::string out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out += indent + line + "\n";
  return out;
}

// Prints FILE; false when its tensors or its limb are unusable (said on stdout, in the report).
bool printInfo(const std::string& path) {
  const WeightsFile w = readWeights(path);
  bool usable = true;
  std::size_t parameters = 0, normalisation = 0;
  for (const auto& t : w.tensors) (t.name.rfind("norm.", 0) == 0 ? normalisation : parameters) += t.data.size();
  std::printf("file             %s\n", path.c_str());
  std::printf("format version   %u\n", w.version);
  std::printf("kind             %s\n", kindDescription(w.kind).c_str());
  std::printf("configuration    %s\n", configuration(w).c_str());
  std::printf("parameters       %zu (and %zu normalisation values)\n", parameters, normalisation);
  try {
    validateTensors(w, path);
    std::printf("tensors          %zu, as the configuration expects\n", w.tensors.size());
  } catch (const std::runtime_error& e) {
    usable = false;
    std::printf("tensors          %zu, NOT as the configuration expects:\n%s", w.tensors.size(),
                indented(e.what(), "  ").c_str());
  }
  std::printf("CRC-32           0x%08x, matches the content\n", storedCrc(path));
  std::printf("metadata         %zu entr%s%s\n", w.metadata.size(), w.metadata.size() == 1 ? "y" : "ies",
              w.version < 2 ? " (format version 1 has none)" : "");
  std::size_t width = 0;
  for (const auto& entry : w.metadata) width = std::max(width, entry.first.size());
  for (const auto& [key, value] : w.metadata) {
    if (key == kLimbMetadataKey) continue;  // last, with its check
    const bool multiline = value.find('\n') != std::string::npos;
    if (multiline)
      std::printf("  %s:\n%s", key.c_str(), indented(value, "    ").c_str());
    else
      std::printf("  %-*s  %s\n", static_cast<int>(width), key.c_str(), value.c_str());
  }
  const auto limb = w.metadata.find(kLimbMetadataKey);
  if (limb == w.metadata.end()) {
    std::printf(
        "limb             not recorded: kt_inverse_node cannot check this model against its IK model "
        "(kt_weights_info --set-limb stamps one)\n");
    return usable;
  }
  try {
    const sim::LimbFile parsed = sim::parseLimbYaml(limb->second, path + " (metadata limb)");
    const auto differences = sim::compareLimbModels(sim::LimbModel{}, parsed.model);
    std::printf("limb             trained for this limb (a limb file, docs/limb_file.md):\n%s",
                indented(limb->second, "    ").c_str());
    if (differences.empty())
      std::printf("  the library's default limb (config/limb.yaml): no parameter differs\n");
    else
      std::printf("  differs from the library's default limb in %zu parameter(s):\n%s", differences.size(),
                  indented(sim::describeDifferences(differences, "default", "this model"), "    ").c_str());
  } catch (const sim::LimbFileError& e) {
    usable = false;
    std::printf("limb             cannot be read: %s\n", e.what());
  }
  return usable;
}

int setLimb(const std::string& limb_path, const std::string& in, const std::string& out, bool force) {
  // Checked first, so that a refused output costs nothing.
  if (auto problem = kt_common::outputProblem({out, force, {in, limb_path}, false})) return fail(*problem);
  WeightsFile w = readWeights(in);
  validateTensors(w, in);  // a model worth stamping: the runtimes would refuse it otherwise
  const sim::LimbFile limb = sim::readLimbFile(limb_path);
  const std::string yaml = sim::toLimbYaml(limb);
  const auto old = w.metadata.find(kLimbMetadataKey);
  if (old != w.metadata.end() && old->second != yaml) {
    std::string change = "replaces the limb " + in + " recorded";
    try {
      const auto differences = sim::compareLimbModels(sim::parseLimbYaml(old->second, in).model, limb.model);
      if (!differences.empty())
        change += ":\n" + indented(sim::describeDifferences(differences, "recorded", limb_path), "  ");
    } catch (const sim::LimbFileError& e) {
      change += std::string(" (which could not be read: ") + e.what() + ")";
    }
    std::printf("kt_weights_info: %s\n", change.c_str());
  }
  w.metadata[kLimbMetadataKey] = yaml;
  w.metadata["limb_source"] = "kt_weights_info --set-limb " + limb_path;
  kt_common::writeOutputBytes({out, force, {in, limb_path}, false}, encodeWeights(w, out));
  std::printf("kt_weights_info: wrote %s: the tensors of %s, the limb of %s\n", out.c_str(), in.c_str(),
              limb_path.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string limb, out;
  std::vector<std::string> files;
  bool force = false;
  kt_common::cli::ArgParser parser;
  parser.option(
      "--set-limb", [&limb](const std::string& value) { limb = value; }, "--set-limb needs a limb file");
  parser.option(
      "--out", [&out](const std::string& value) { out = value; }, "--out needs a file");
  parser.flag("--force", force);
  parser.positionals([&files](const std::string& file) { files.push_back(file); },
                     [](const std::string& argument) { return argument.rfind("--", 0) != 0; });
  parser.unknownMessage([](const std::string& argument) { return "unknown option '" + argument + "'"; });
  bool help = false;
  const std::string problem = parser.parse(std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc), help);
  if (help) {
    std::cout << kUsage << kt_common::forceFlagHelp();
    return 0;
  }
  if (!problem.empty()) return usageError(problem);
  if (files.size() != 1) return usageError("expected one weights file, got " + std::to_string(files.size()));
  try {
    if (limb.empty()) {
      if (!out.empty() || force) return usageError("--out and --force go with --set-limb");
      return printInfo(files[0]) ? 0 : 1;
    }
    if (out.empty()) return usageError("--set-limb needs --out OUT");
    return setLimb(limb, files[0], out, force);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}
