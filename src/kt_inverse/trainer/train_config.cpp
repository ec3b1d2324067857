#include "train_config.hpp"

#include <sys/stat.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace kt_inverse {
namespace trainer {
namespace {

constexpr std::string_view kExtension = ".yaml";
// A configuration is about 20 lines; the bound keeps a crafted file from growing the parser's memory.
constexpr std::size_t kMaxConfigBytes = 64 * 1024;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool endsWith(const std::string& s, std::string_view tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// "origin:LINE" where yaml-cpp knows the line, else "origin".
std::string at(const std::string& origin, const YAML::Mark& mark) {
  return mark.is_null() ? origin : origin + ":" + std::to_string(mark.line + 1);
}

// Nothing but comments, blank lines and document markers (yaml-cpp also reads a lone "," as an empty document).
bool blank(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    line = trim(line.substr(0, line.find('#')));
    if (!line.empty() && line != "---" && line != "...") return false;
  }
  return true;
}

// YAML::Load reads the first document and ignores the others. The parser is asked for two documents at most: on
// some crafted text it reports documents without end (kt_cosserat_sim's limb_file.cpp, fuzzed).
bool severalDocuments(const std::string& text) {
  std::istringstream in(text);
  struct Ignore : YAML::EventHandler {
    void OnDocumentStart(const YAML::Mark&) override {}
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
    void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
    void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
    void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
    void OnMapEnd() override {}
  } handler;
  YAML::Parser parser(in);
  int documents = 0;
  while (documents < 2 && parser.HandleNextDocument(handler)) ++documents;
  return documents > 1;
}

std::string nodeKind(const YAML::Node& node) {
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  if (node.IsNull()) return "no value";
  return "'" + node.Scalar() + "'";
}

template <typename T>
T parseNumber(const std::string& key, const std::string& value, const std::string& where) {
  std::istringstream in(value);
  T out{};
  in >> out;
  if (in.fail() || !in.eof()) throw std::runtime_error(where + ": " + key + ": not a number: '" + value + "'");
  return out;
}

void setKey(TrainConfig& c, const std::string& key, const std::string& value, const std::string& where) {
  // The whole-number keys with their least value, the real ones; each key is a field of `c`.
  const std::map<std::string, std::pair<int*, int>> integers = {
      {"n_layer", {&c.n_layer, 1}},       {"n_head", {&c.n_head, 1}},
      {"n_embd", {&c.n_embd, 1}},         {"block_size", {&c.block_size, 1}},
      {"seq_len", {&c.seq_len, 0}},       {"window_stride", {&c.window_stride, 1}},
      {"hidden", {&c.hidden, 1}},         {"epochs", {&c.epochs, 0}},
      {"batch_size", {&c.batch_size, 1}}, {"max_train_episodes", {&c.max_train_episodes, 0}},
      {"threads", {&c.threads, 1}},       {"max_train_windows", {&c.max_train_windows, 0}}};
  const std::map<std::string, double*> reals = {{"lr", &c.lr},
                                                {"min_lr", &c.min_lr},
                                                {"warmup_fraction", &c.warmup_fraction},
                                                {"beta1", &c.beta1},
                                                {"beta2", &c.beta2},
                                                {"weight_decay", &c.weight_decay},
                                                {"grad_clip", &c.grad_clip}};
  if (const auto it = integers.find(key); it != integers.end()) {
    const auto [field, least] = it->second;
    *field = parseNumber<int>(key, value, where);
    if (*field < least) throw std::runtime_error(where + ": " + key + " must be >= " + std::to_string(least));
  } else if (const auto real = reals.find(key); real != reals.end()) {
    *real->second = parseNumber<double>(key, value, where);
  } else if (key == "loss_pair_weight" || key == "loss_common_weight") {
    double& field = key == "loss_pair_weight" ? c.loss_pair_weight : c.loss_common_weight;
    field = parseNumber<double>(key, value, where);
    // Bounded: a huge weight overflows the float loss, and the training would go on with NaN gradients.
    if (!(field >= 0.0 && field <= 1000.0)) throw std::runtime_error(where + ": " + key + " must be in [0, 1000]");
  } else if (key == "model") {
    if (value != "window" && value != "stream" && value != "ffnn")
      throw std::runtime_error(where + ": model must be window, stream or ffnn, not '" + value + "'");
    c.model = value;
  } else if (key == "seed") {
    c.seed = parseNumber<unsigned long long>(key, value, where);
  } else {
    throw std::runtime_error(where + ": unknown key '" + key + "'");
  }
}

}  // namespace

TrainConfig parseTrainConfig(const std::string& text, const std::string& origin) {
  if (text.size() > kMaxConfigBytes)
    throw std::runtime_error(origin + ": more than " + std::to_string(kMaxConfigBytes) +
                             " bytes; a configuration is about 20 lines");
  YAML::Node root;
  try {
    root = YAML::Load(text);
    if (root.IsMap() && severalDocuments(text))
      throw std::runtime_error(origin + ": holds more than one YAML document");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(at(origin, e.mark) + ": malformed YAML: " + e.msg);
  }
  TrainConfig c;
  if (root.IsNull() && blank(text)) {  // an empty file, or comments only: the defaults
    validateTrainConfig(c, origin);
    return c;
  }
  if (!root.IsMap())
    throw std::runtime_error(at(origin, root.Mark()) + ": expected a map of key: value lines, found " + nodeKind(root));
  std::set<std::string> seen;
  for (const auto& entry : root) {
    const std::string where = at(origin, entry.first.Mark());
    if (!entry.first.IsScalar())
      throw std::runtime_error(where + ": a key must be a name, not " + nodeKind(entry.first));
    const std::string key = entry.first.Scalar();
    if (!seen.insert(key).second) throw std::runtime_error(where + ": duplicate key '" + key + "'");
    if (entry.second.IsNull()) throw std::runtime_error(where + ": " + key + " has no value");
    if (!entry.second.IsScalar())
      throw std::runtime_error(where + ": " + key + " must be one value, not " + nodeKind(entry.second));
    setKey(c, key, entry.second.Scalar(), where);
  }
  validateTrainConfig(c, origin);
  return c;
}

void validateTrainConfig(const TrainConfig& c, const std::string& origin) {
  if (c.model != "ffnn" && c.n_embd % c.n_head != 0)
    throw std::runtime_error(origin + ": n_embd must be a multiple of n_head");
  if (c.loss_pair_weight == 0.0 && c.loss_common_weight == 0.0)
    throw std::runtime_error(origin + ": loss_pair_weight and loss_common_weight are both 0 (nothing to train on)");
}

bool weightedLoss(const TrainConfig& c) { return c.loss_pair_weight != 1.0 || c.loss_common_weight != 1.0; }

TrainConfig loadTrainConfig(const std::string& path) {
  // stat first: a FIFO would block the read, a device (/dev/zero) would fill the memory
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0)
    throw std::runtime_error("cannot read configuration " + path + ": " + std::strerror(errno));
  if (!S_ISREG(info.st_mode)) throw std::runtime_error("cannot read configuration " + path + ": not a regular file");
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read configuration " + path);
  std::string text(kMaxConfigBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  TrainConfig c = parseTrainConfig(text, path);
  auto slash = path.find_last_of('/');
  std::string stem = slash == std::string::npos ? path : path.substr(slash + 1);
  if (endsWith(stem, kExtension) && stem.size() > kExtension.size()) stem.resize(stem.size() - kExtension.size());
  c.name = stem;
  return c;
}

std::string resolveConfigPath(const std::string& name_or_path, const std::string& config_dir) {
  if (name_or_path.find('/') == std::string::npos && !endsWith(name_or_path, kExtension))
    return config_dir + "/" + name_or_path + std::string(kExtension);
  return name_or_path;
}

void applyOverride(TrainConfig& config, const std::string& key_value) {
  const auto eq = key_value.find('=');
  if (eq == std::string::npos) throw std::runtime_error("--set expects key=value, got '" + key_value + "'");
  setKey(config, trim(key_value.substr(0, eq)), trim(key_value.substr(eq + 1)), "--set " + key_value);
}

std::string describe(const TrainConfig& c) {
  std::ostringstream o;
  o << "config " << c.name << ": model=" << c.model;
  if (c.model == "ffnn")
    o << " hidden=" << c.hidden;
  else
    o << " n_layer=" << c.n_layer << " n_head=" << c.n_head << " n_embd=" << c.n_embd << " block_size=" << c.block_size;
  o << " epochs=" << c.epochs << " batch_size=" << c.batch_size << " lr=" << c.lr << " min_lr=" << c.min_lr
    << " warmup_fraction=" << c.warmup_fraction << " weight_decay=" << c.weight_decay << " seed=" << c.seed;
  if (weightedLoss(c))
    o << " loss_pair_weight=" << c.loss_pair_weight << " loss_common_weight=" << c.loss_common_weight;
  return o.str();
}

std::string toConfigText(const TrainConfig& c) {
  std::ostringstream o;
  o.precision(17);
  o << "model: " << c.model << "\nn_layer: " << c.n_layer << "\nn_head: " << c.n_head << "\nn_embd: " << c.n_embd
    << "\nblock_size: " << c.block_size << "\nseq_len: " << c.seq_len << "\nwindow_stride: " << c.window_stride
    << "\nhidden: " << c.hidden << "\nepochs: " << c.epochs << "\nbatch_size: " << c.batch_size << "\nlr: " << c.lr
    << "\nmin_lr: " << c.min_lr << "\nwarmup_fraction: " << c.warmup_fraction << "\nweight_decay: " << c.weight_decay
    << "\nbeta1: " << c.beta1 << "\nbeta2: " << c.beta2 << "\ngrad_clip: " << c.grad_clip
    << "\nloss_pair_weight: " << c.loss_pair_weight << "\nloss_common_weight: " << c.loss_common_weight
    << "\nmax_train_episodes: " << c.max_train_episodes << "\nmax_train_windows: " << c.max_train_windows
    << "\nseed: " << c.seed << "\nthreads: " << c.threads << "\n";
  return o.str();
}

}  // namespace trainer
}  // namespace kt_inverse
