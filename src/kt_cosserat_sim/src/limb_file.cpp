#include "kt_cosserat_sim/limb_file.hpp"

#include "kt_cosserat_sim/limb_file_fields.hpp"
#include "kt_cosserat_sim/shortest_decimal.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

namespace kt_cosserat_sim {
namespace {

// Bounds of what yaml-cpp is given (peak memory of kt_forward --limb, /usr/bin/time). Its tree costs about 500 bytes
// a node: the 1 MiB flow map "{0,0,...}", a million nodes, peaked at 489 MiB when loaded. Counting the nodes before
// the tree is built is not enough: yaml-cpp's scanner reads a flow collection whole before its first event, and the
// same file still peaked at 188 MiB. At 64 KiB the worst flow collection tried peaks at 15 MiB. The shipped limb
// file, comments and all, is 3 KB and about 60 nodes.
constexpr std::size_t kMaxLimbFileBytes = 64 << 10;
constexpr std::size_t kMaxLimbFileNodes = 1000;

std::string sizeProblem(unsigned long long bytes) {
  return "is " + std::to_string(bytes) + " bytes; a limb file has at most " + std::to_string(kMaxLimbFileBytes) +
         " (64 KiB)";
}

constexpr double kPi = 3.14159265358979323846;

// ---- numbers as rosparam reads them ----
// The nodes get the file through rosparam, which reads YAML 1.1 with PyYAML: a plain scalar is an int or a float
// only when it matches PyYAML's implicit resolvers below (70e3 and 1e-9 do not: strings), and rosparam adds the
// angles deg(x) and rad(expression). The file reader accepts exactly these numbers, so that a limb file that works
// with a tool also works in a launch file; yaml-cpp alone (YAML 1.2) would take 70e3.
// A cursor over a scalar, for the patterns below.
struct Scan {
  const std::string& text;
  std::size_t at = 0;
  bool end() const { return at == text.size(); }
  // Takes one character of `set` (a NUL byte is in no set).
  bool one(const char* set) {
    if (at < text.size() && text[at] != '\0' && std::strchr(set, text[at])) {
      ++at;
      return true;
    }
    return false;
  }
  std::size_t many(const char* set) {
    std::size_t n = 0;
    while (one(set)) ++n;
    return n;
  }
};

constexpr const char* kDigits = "0123456789";
constexpr const char* kDigitsOrUnderscore = "0123456789_";

// (?::[0-5]?[0-9])+, PyYAML's sexagesimal tail. Taking two digits whenever the first is 0-5 is what the regular
// expression matches: what may follow the tail (':', '.' or the end) is never a digit.
bool sexagesimalTail(Scan& c) {
  int groups = 0;
  while (c.one(":")) {
    const bool two = c.at + 1 < c.text.size() && c.text[c.at] >= '0' && c.text[c.at] <= '5' &&
                     std::isdigit(static_cast<unsigned char>(c.text[c.at + 1]));
    if (two) {
      c.at += 2;
    } else if (!c.one(kDigits)) {
      return false;
    }
    ++groups;
  }
  return groups > 0;
}

// (?:[eE][-+][0-9]+)?: false only for an exponent that is there and malformed.
bool optionalExponent(Scan& c) { return !c.one("eE") || (c.one("-+") && c.many(kDigits) > 0); }

// PyYAML's int resolver: [-+]?0b[0-1_]+ | [-+]?0[0-7_]+ | [-+]?(?:0|[1-9][0-9_]*) | [-+]?0x[0-9a-fA-F_]+ |
// [-+]?[1-9][0-9_]*(?::[0-5]?[0-9])+
bool isYamlInt(const std::string& text) {
  Scan c{text};
  c.one("-+");
  if (c.one("0")) {
    if (c.end()) return true;
    if (c.one("b")) return c.many("01_") > 0 && c.end();
    if (c.one("x")) return c.many("0123456789abcdefABCDEF_") > 0 && c.end();
    return c.many("01234567_") > 0 && c.end();
  }
  if (!c.one("123456789")) return false;
  c.many(kDigitsOrUnderscore);
  return c.end() || (sexagesimalTail(c) && c.end());
}

// PyYAML's float resolver: [-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+][0-9]+)? | \.[0-9][0-9_]*(?:[eE][-+][0-9]+)? |
// [-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\.[0-9_]* | [-+]?\.(?:inf|Inf|INF) | \.(?:nan|NaN|NAN)
bool isYamlFloat(const std::string& text) {
  if (text == ".nan" || text == ".NaN" || text == ".NAN") return true;
  Scan c{text};
  const bool sign = c.one("-+");
  const std::string rest = text.substr(c.at);
  if (rest == ".inf" || rest == ".Inf" || rest == ".INF") return true;
  if (c.one(".")) {  // .5: no sign in PyYAML's pattern
    if (sign || !c.one(kDigits)) return false;
    c.many(kDigitsOrUnderscore);
    return optionalExponent(c) && c.end();
  }
  if (!c.one(kDigits)) return false;
  c.many(kDigitsOrUnderscore);
  if (!c.one(".")) {
    if (!sexagesimalTail(c) || !c.one(".")) return false;
    c.many(kDigitsOrUnderscore);
    return c.end();
  }
  c.many(kDigitsOrUnderscore);
  return optionalExponent(c) && c.end();
}

bool isYamlNull(const std::string& s) { return s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL"; }

bool isYamlBool(const std::string& s) {
  static const std::set<std::string> names = {"yes",   "Yes",   "YES",   "no", "No", "NO", "true", "True", "TRUE",
                                              "false", "False", "FALSE", "on", "On", "ON", "off",  "Off",  "OFF"};
  return names.count(s) != 0;
}

std::string withoutUnderscores(std::string s) {
  s.erase(std::remove(s.begin(), s.end(), '_'), s.end());
  return s;
}

// Splits the sign off `s` (after the underscores are removed).
double takeSign(std::string& s) {
  double sign = 1.0;
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) {
    sign = s[0] == '-' ? -1.0 : 1.0;
    s.erase(0, 1);
  }
  return sign;
}

// "1:30:15.5" in base 60, as PyYAML's sexagesimal numbers.
double sexagesimal(const std::string& s) {
  double value = 0.0;
  std::istringstream parts(s);
  for (std::string part; std::getline(parts, part, ':');) value = 60.0 * value + std::strtod(part.c_str(), nullptr);
  return value;
}

// The value of a scalar that isYamlInt, as PyYAML's construct_yaml_int computes it; nullopt beyond the
// range of a double's integers (the fields are ints and doubles; rosparam's XML-RPC ints are 32 bits).
std::optional<double> yamlIntValue(const std::string& text) {
  std::string s = withoutUnderscores(text);
  const double sign = takeSign(s);
  if (s.find(':') != std::string::npos) return sign * sexagesimal(s);
  int base = 10;
  std::size_t skip = 0;
  if (s.size() > 1 && s[0] == '0') {
    base = s[1] == 'b' ? 2 : s[1] == 'x' ? 16 : 8;
    skip = base == 8 ? 1 : 2;
  }
  errno = 0;
  const unsigned long long value = std::strtoull(s.c_str() + skip, nullptr, base);
  if (errno == ERANGE || value > (1ULL << 53)) return std::nullopt;
  return sign * static_cast<double>(value);
}

// The value of a scalar that isYamlFloat, as PyYAML's construct_yaml_float computes it.
double yamlFloatValue(const std::string& text) {
  std::string s = withoutUnderscores(text);
  std::string lower = s;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower == ".nan") return std::numeric_limits<double>::quiet_NaN();
  const double sign = takeSign(s);
  lower = lower.substr(lower.size() - s.size());
  if (lower == ".inf") return sign * std::numeric_limits<double>::infinity();
  if (s.find(':') != std::string::npos) return sign * sexagesimal(s);
  return sign * std::strtod(s.c_str(), nullptr);
}

// Python's float(text): what rosparam's deg(...) and !degrees take.
std::optional<double> pythonFloat(const std::string& text) {
  const std::string s = withoutUnderscores(text);
  const char* begin = s.c_str();
  while (std::isspace(static_cast<unsigned char>(*begin))) ++begin;
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  if (end == begin) return std::nullopt;
  while (std::isspace(static_cast<unsigned char>(*end))) ++end;
  if (*end != '\0') return std::nullopt;
  return value;
}

// rosparam's rad(...) and !radians evaluate a Python expression in pi; this reads the arithmetic of one
// (numbers, pi, + - * /, parentheses), which is what an angle needs, and nothing that could run code.
class AngleExpression {
 public:
  explicit AngleExpression(const std::string& text) : text_(text) {}
  std::optional<double> evaluate() {
    const std::optional<double> value = sum();
    skipSpaces();
    if (!value || position_ != text_.size()) return std::nullopt;
    return value;
  }

 private:
  void skipSpaces() {
    while (position_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[position_]))) ++position_;
  }
  bool take(char c) {
    skipSpaces();
    if (position_ < text_.size() && text_[position_] == c) {
      ++position_;
      return true;
    }
    return false;
  }
  std::optional<double> sum() {
    std::optional<double> value = product();
    while (value) {
      if (take('+')) {
        const auto right = product();
        value = right ? std::optional<double>(*value + *right) : std::nullopt;
      } else if (take('-')) {
        const auto right = product();
        value = right ? std::optional<double>(*value - *right) : std::nullopt;
      } else {
        break;
      }
    }
    return value;
  }
  std::optional<double> product() {
    std::optional<double> value = factor();
    while (value) {
      if (take('*')) {
        const auto right = factor();
        value = right ? std::optional<double>(*value * *right) : std::nullopt;
      } else if (take('/')) {
        const auto right = factor();
        value = right && *right != 0.0 ? std::optional<double>(*value / *right) : std::nullopt;
      } else {
        break;
      }
    }
    return value;
  }
  std::optional<double> factor() {
    if (++depth_ > 64) return std::nullopt;  // bounded recursion for a crafted "((((..."
    std::optional<double> value;
    if (take('-')) {
      value = factor();
      if (value) value = -*value;
    } else if (take('+')) {
      value = factor();
    } else if (take('(')) {
      value = sum();
      if (!take(')')) value.reset();
    } else if (text_.compare(position_, 2, "pi") == 0) {
      position_ += 2;
      value = kPi;
    } else {
      const char* begin = text_.c_str() + position_;
      char* end = nullptr;
      const double number = std::strtod(begin, &end);
      if (end != begin && (std::isdigit(static_cast<unsigned char>(*begin)) || *begin == '.')) {
        position_ += static_cast<std::size_t>(end - begin);
        value = number;
      }
    }
    --depth_;
    return value;
  }

  const std::string& text_;
  std::size_t position_ = 0;
  int depth_ = 0;
};

// ---- reading ----
class FileReader {
 public:
  FileReader(const YAML::Node& root, const std::string& source) : source_(source) {
    if (root.IsNull()) return;  // an empty file (or comments only): every default
    if (!root.IsMap()) fail("", root, "the limb file must be a map of keys (geometry:, material:, ...)");
    flatten(root, "");
  }

  void real(const char* key, double& value) {
    if (const YAML::Node* node = find(key)) value = number(key, *node);
  }

  void integer(const char* key, int& value) {
    const YAML::Node* node = find(key);
    if (!node) return;
    const double number = this->number(key, *node);
    // roscpp rounds a double to an int parameter; a count with a fraction is more likely a mistake: refused.
    if (!(number == std::floor(number) && number >= INT_MIN && number <= INT_MAX)) {
      fail(key, *node, "must be an integer, is '" + node->Scalar() + "'");
    }
    value = static_cast<int>(number);
  }

  void reals(const char* key, double* values, std::size_t n) {
    const YAML::Node* node = find(key);
    if (!node) return;
    if (!node->IsSequence()) fail(key, *node, "must be a list of " + std::to_string(n) + " numbers");
    if (node->size() != n) {
      fail(key, *node, "must have " + std::to_string(n) + " entries, has " + std::to_string(node->size()));
    }
    for (std::size_t i = 0; i < n; ++i) {
      values[i] = number(std::string(key) + "[" + std::to_string(i) + "]", (*node)[i]);
    }
  }

  template <typename Enum, std::size_t N>
  void choice(const char* key, Enum& value, const EnumName<Enum> (&names)[N]) {
    const YAML::Node* node = find(key);
    if (!node) return;
    std::string allowed;
    for (std::size_t i = 0; i < N; ++i) {
      allowed += (i == 0 ? "'" : i + 1 == N ? " or '" : ", '") + std::string(names[i].name) + "'";
      if (node->IsScalar() && node->Scalar() == names[i].name) {
        value = names[i].value;
        return;
      }
    }
    fail(key, *node, "must be " + allowed + (node->IsScalar() ? ", is '" + node->Scalar() + "'" : ""));
  }

  // After the fields: a key left over is unknown.
  void rejectUnknownKeys() const {
    for (const auto& [key, node] : keys_) {
      if (!used_.count(key)) fail(key, node, unknownKeyProblem(key));
    }
  }

 private:
  static std::string unknownKeyProblem(const std::string& key) {
    static const std::set<std::string> node_keys = {"publish_rate", "world_frame", "base_frame", "tip_frame",
                                                    "markers"};
    if (node_keys.count(key.substr(0, key.find('/')))) {
      return "unknown key: a parameter of limb_sim_node, not of the limb (it belongs in kt_cosserat_sim's "
             "config/limb_sim.yaml)";
    }
    return "unknown key (a typo? the keys are listed in kt_cosserat_sim/docs/limb_file.md)";
  }

  [[noreturn]] void fail(const std::string& key, const YAML::Node& node, const std::string& problem) const {
    std::string where = source_ + ": ";
    if (!key.empty()) where += key + ": ";
    const YAML::Mark mark = node.Mark();
    throw LimbFileError(where + problem + (mark.is_null() ? "" : " (line " + std::to_string(mark.line + 1) + ")"));
  }

  void flatten(const YAML::Node& map, const std::string& prefix) {
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar()) fail(prefix, it->first, "a key must be a plain name");
      const std::string key = prefix + it->first.Scalar();
      const bool section = prefix.empty() && std::find(std::begin(kLimbFileSections), std::end(kLimbFileSections),
                                                       key) != std::end(kLimbFileSections);
      if (section) {
        // yaml-cpp keeps both maps of a section written twice, PyYAML (rosparam) only the last: refused, so that no
        // reader merges what another drops.
        if (!sections_.insert(key).second) {
          fail(key, it->first, "duplicate section (write its keys in one " + key + ":)");
        }
        if (!it->second.IsMap() && !it->second.IsNull()) fail(key, it->second, "must be a map of " + key + "/ keys");
        if (it->second.IsMap()) flatten(it->second, key + "/");
        continue;
      }
      if (!keys_.emplace(key, it->second).second) fail(key, it->first, "duplicate key");
    }
  }

  const YAML::Node* find(const std::string& key) {
    const auto it = keys_.find(key);
    if (it == keys_.end()) return nullptr;
    used_.insert(key);
    return &it->second;
  }

  double number(const std::string& key, const YAML::Node& node) const {
    if (!node.IsScalar()) fail(key, node, node.IsNull() ? "has no value" : "must be a number");
    const std::string& text = node.Scalar();
    const std::string& tag = node.Tag();
    if (tag == "!degrees" || tag == "!radians") return angle(key, node, tag == "!degrees", text);
    if (tag == "tag:yaml.org,2002:float" || tag == "tag:yaml.org,2002:int") {
      if (const auto value = pythonFloat(text)) return *value;
      fail(key, node, "'" + text + "' is not a number");
    }
    if (tag != "?") {
      fail(key, node, "must be a number, is " + (tag == "!" ? "the quoted string '" + text + "'" : "tagged " + tag));
    }
    if (isYamlFloat(text)) return yamlFloatValue(text);
    if (isYamlInt(text)) {
      if (const auto value = yamlIntValue(text)) return *value;
      fail(key, node, "'" + text + "' is out of range");
    }
    // rosparam's implicit resolvers ^deg\([^\)]*\)$ and ^rad\([^\)]*\)$: no ')' inside.
    if (text.size() > 4 && text.find(')') == text.size() - 1 &&
        (text.compare(0, 4, "deg(") == 0 || text.compare(0, 4, "rad(") == 0)) {
      return angle(key, node, text[0] == 'd', text.substr(4, text.size() - 5));
    }
    if (isYamlNull(text)) fail(key, node, "has no value");
    if (isYamlBool(text)) fail(key, node, "must be a number, is the boolean '" + text + "'");
    if (const auto value = pythonFloat(text)) {
      fail(key, node,
           "'" + text +
               "' is a string, not a number, in YAML 1.1 (rosparam, roslaunch): write a dot and a "
               "signed exponent (7.0e+4 for 70e3, 1.0e-9 for 1e-9) or " +
               yamlNumber(*value));
    }
    fail(key, node, "must be a number, is '" + text + "'");
  }

  double angle(const std::string& key, const YAML::Node& node, bool degrees, const std::string& text) const {
    if (degrees) {
      if (const auto value = pythonFloat(text)) return *value * kPi / 180.0;
      fail(key, node, "'" + text + "' is not a number of degrees");
    }
    if (const auto value = AngleExpression(text).evaluate()) return *value;
    fail(key, node, "'" + text + "' is not an angle in radians (numbers, pi, + - * / and parentheses)");
  }

  const std::string& source_;
  std::map<std::string, YAML::Node> keys_;
  std::set<std::string> sections_;
  std::set<std::string> used_;
};

// Checks, in one pass of yaml-cpp's event parser and before any tree is built, that `text` is one YAML document of
// at most kMaxLimbFileNodes nodes (every key, value and list entry is one). yaml-cpp 0.7's LoadAll never returns on
// some inputs (a lone ","): its parser reports one more document without consuming any input, and LoadAll collects
// them until memory runs out (24 GB in 3 minutes, found by fuzz_limb_file); the parser is therefore asked for two
// documents at most.
void checkDocumentSize(const std::string& text, const std::string& source) {
  class Census : public YAML::EventHandler {
   public:
    explicit Census(const std::string& source) : source_(source) {}
    void OnDocumentStart(const YAML::Mark&) override {}
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { count(mark); }
    void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { count(mark); }
    void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string&) override {
      count(mark);
    }
    void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                         YAML::EmitterStyle::value) override {
      count(mark);
    }
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
      count(mark);
    }
    void OnMapEnd() override {}

   private:
    // Throwing ends the parse: no tree is built, and no event beyond the bound is handled.
    void count(const YAML::Mark& mark) {
      if (++nodes_ <= kMaxLimbFileNodes) return;
      throw LimbFileError(source_ + ": holds more than " + std::to_string(kMaxLimbFileNodes) +
                          " YAML nodes (keys, values, list entries); a limb file has about 60 (line " +
                          std::to_string(mark.line + 1) + ")");
    }
    const std::string& source_;
    std::size_t nodes_ = 0;
  } census(source);
  std::istringstream in(text);
  YAML::Parser parser(in);
  int documents = 0;
  while (documents < 2 && parser.HandleNextDocument(census)) ++documents;
  if (documents > 1) throw LimbFileError(source + ": holds more than one YAML document; a limb file is one");
}

// ---- writing ----
class YamlWriter {
 public:
  void real(const char* key, double value) { line(key, yamlNumber(value)); }
  void integer(const char* key, int value) { line(key, std::to_string(value)); }
  void reals(const char* key, const double* values, std::size_t n) {
    std::string list = "[";
    for (std::size_t i = 0; i < n; ++i) list += (i ? ", " : "") + yamlNumber(values[i]);
    line(key, list + "]");
  }
  template <typename Enum, std::size_t N>
  void choice(const char* key, Enum value, const EnumName<Enum> (&names)[N]) {
    line(key, nameOf(value, names));
  }
  std::string text() const { return out_.str(); }

 private:
  // Opens the key's section when it changes: the fields are visited section by section.
  void line(const std::string& key, const std::string& value) {
    const auto slash = key.find('/');
    const std::string section = slash == std::string::npos ? "" : key.substr(0, slash);
    if (section != section_ && !section.empty()) out_ << section << ":\n";
    section_ = section;
    out_ << (section.empty() ? "" : "  ") << key.substr(slash == std::string::npos ? 0 : slash + 1) << ": " << value
         << "\n";
  }

  std::ostringstream out_;
  std::string section_;
};

// ---- comparing ----
// Every model parameter as (key, number): lists element by element, choices by their index.
class Flattener {
 public:
  void real(const char* key, double value) { values.emplace_back(key, value); }
  void reals(const char* key, const double* v, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) values.emplace_back(std::string(key) + "[" + std::to_string(i) + "]", v[i]);
  }
  template <typename Enum, std::size_t N>
  void choice(const char* key, Enum value, const EnumName<Enum> (&names)[N]) {
    for (std::size_t i = 0; i < N; ++i) {
      if (names[i].value == value) values.emplace_back(key, static_cast<double>(i));
    }
  }
  std::vector<std::pair<std::string, double>> values;
};

std::string formatValue(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

}  // namespace

std::string yamlNumber(double value) {
  if (std::isnan(value)) return ".nan";
  if (std::isinf(value)) return value > 0 ? ".inf" : "-.inf";
  std::string text = shortestDecimal(value);
  const auto e = text.find('e');
  if (text.find('.') == std::string::npos) text.insert(e == std::string::npos ? text.size() : e, ".0");
  return text;
}

std::optional<std::string> validate(const LimbFile& limb) {
  if (auto problem = validate(limb.model)) return problem;
  if (auto problem = validate(limb.solver)) return "solver: " + *problem;
  if (limb.solver_kind == SolverKind::kShooting && limb.model.axial_law != AxialLaw::kInextensible) {
    return std::string("solver/method shooting implements the inextensible axial law only");
  }
  if (limb.solver_kind == SolverKind::kShooting && limb.model.tendon_friction != 0.0) {
    return std::string("solver/method shooting implements frictionless tendons only (tendon_friction 0)");
  }
  if (limb.solver_kind == SolverKind::kShooting && limb.solver.nodes > kMaxShootingNodes) {
    return "solver/method shooting takes at most " + std::to_string(kMaxShootingNodes) + " nodes, solver/nodes is " +
           std::to_string(limb.solver.nodes);
  }
  return std::nullopt;
}

LimbFile parseLimbYaml(const std::string& text, const std::string& source) {
  if (text.size() > kMaxLimbFileBytes) throw LimbFileError(source + ": " + sizeProblem(text.size()));
  YAML::Node root;
  try {
    checkDocumentSize(text, source);
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const std::string line = e.mark.is_null() ? "" : " (line " + std::to_string(e.mark.line + 1) + ")";
    throw LimbFileError(source + ": malformed YAML: " + e.msg + line);
  }
  LimbFile limb;
  FileReader reader(root, source);
  visitLimbFields(limb.model, limb.solver, limb.solver_kind, reader);
  reader.rejectUnknownKeys();
  if (auto problem = validate(limb)) throw LimbFileError(source + ": invalid limb: " + *problem);
  return limb;
}

LimbFile readLimbFile(const std::string& path) {
  // O_NONBLOCK: opening a FIFO returns at once (it is refused below by fstat) instead of waiting for a writer.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw LimbFileError(path + ": cannot open: " + std::strerror(errno));
  std::string text;
  struct stat info {};
  std::string problem;
  if (::fstat(fd, &info) != 0) {
    problem = std::string("cannot stat: ") + std::strerror(errno);
  } else if (!S_ISREG(info.st_mode)) {
    problem = S_ISDIR(info.st_mode) ? "is a directory, not a limb file" : "is not a regular file";
  } else if (static_cast<unsigned long long>(info.st_size) > kMaxLimbFileBytes) {
    problem = sizeProblem(static_cast<unsigned long long>(info.st_size));
  } else {
    // Read at most one byte beyond the limit: a file that grew after fstat is still bounded.
    char buffer[65536];
    while (text.size() <= kMaxLimbFileBytes) {
      const ssize_t n = ::read(fd, buffer, sizeof buffer);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        problem = std::string("cannot read: ") + std::strerror(errno);
        break;
      }
      if (n == 0) break;
      text.append(buffer, static_cast<std::size_t>(n));
    }
    if (problem.empty() && text.size() > kMaxLimbFileBytes) problem = "grew beyond 64 KiB while it was read";
  }
  ::close(fd);
  if (!problem.empty()) throw LimbFileError(path + ": " + problem);
  return parseLimbYaml(text, path);
}

std::string toLimbYaml(const LimbFile& limb) {
  YamlWriter writer;
  visitLimbFields(limb.model, limb.solver, limb.solver_kind, writer);
  return writer.text();
}

double LimbParameterDifference::relative() const {
  const double scale = std::max(std::abs(a), std::abs(b));
  return scale == 0.0 ? 0.0 : std::abs(a - b) / scale;
}

std::vector<LimbParameterDifference> compareLimbModels(const LimbModel& a, const LimbModel& b,
                                                       double relative_tolerance) {
  Flattener fa, fb;
  visitLimbModelFields(a, fa);
  visitLimbModelFields(b, fb);
  std::vector<LimbParameterDifference> differences;
  for (std::size_t i = 0; i < fa.values.size(); ++i) {
    LimbParameterDifference d{fa.values[i].first, fa.values[i].second, fb.values[i].second};
    if (d.a == d.b || (std::isnan(d.a) && std::isnan(d.b))) continue;
    if (!(d.relative() <= relative_tolerance)) differences.push_back(d);
  }
  return differences;
}

std::string LimbParameterDifference::describe(const std::string& a_name, const std::string& b_name) const {
  std::string text = formatValue(a) + " (" + a_name + ") vs " + formatValue(b) + " (" + b_name + ")";
  // The change from a to b: "+25 %" for a Young's modulus x 1.25.
  if (a != 0.0 && std::isfinite(a) && std::isfinite(b)) {
    const double percent = 100.0 * (b - a) / std::abs(a);
    text += ", " + std::string(percent > 0 ? "+" : "") + formatValue(percent) + " %";
  }
  return text;
}

std::string describeDifferences(const std::vector<LimbParameterDifference>& differences, const std::string& a_name,
                                const std::string& b_name) {
  std::string text;
  for (const LimbParameterDifference& d : differences) text += d.key + ": " + d.describe(a_name, b_name) + "\n";
  return text;
}

}  // namespace kt_cosserat_sim
