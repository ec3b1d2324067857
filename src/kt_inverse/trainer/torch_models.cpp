#include "torch_models.hpp"

#include <cmath>
#include <stdexcept>

#include "reference_forward.hpp"

namespace kt_inverse {
namespace trainer {
namespace {

bool startsWith(const std::string& s, const std::string& p) { return s.compare(0, p.size(), p) == 0; }
bool endsWith(const std::string& s, const std::string& p) {
  return s.size() >= p.size() && s.compare(s.size() - p.size(), p.size(), p) == 0;
}
bool isLayerNorm(const std::string& n) {
  return n.find(".ln1.") != std::string::npos || n.find(".ln2.") != std::string::npos || startsWith(n, "ln_f.");
}

std::vector<TensorSpec> specsOf(ModelKind kind, const GptConfig& gpt, const FfnnConfig& ffnn) {
  if (kind == ModelKind::kFfnn) return expectedFfnnTensors(ffnn);
  GptConfig g = gpt;
  g.positions = kind == ModelKind::kGptWindow ? GptConfig::Positions::kLearned : GptConfig::Positions::kAlibi;
  return expectedGptTensors(g);
}

torch::Tensor fromData(const std::vector<float>& data, const std::vector<uint32_t>& shape) {
  std::vector<int64_t> sizes(shape.begin(), shape.end());
  return torch::from_blob(const_cast<float*>(data.data()), sizes, torch::kFloat32).clone();
}

NamedTensor toNamed(const std::string& name, const torch::Tensor& t) {
  NamedTensor n;
  n.name = name;
  torch::Tensor c = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
  for (int64_t s : c.sizes()) n.shape.push_back(static_cast<uint32_t>(s));
  n.data.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  return n;
}

}  // namespace

TorchModel TorchModel::create(ModelKind kind, const GptConfig& gpt_in, const FfnnConfig& ffnn) {
  TorchModel m;
  m.kind = kind;
  m.gpt = gpt_in;
  m.gpt.positions = kind == ModelKind::kGptStream ? GptConfig::Positions::kAlibi : GptConfig::Positions::kLearned;
  m.ffnn = ffnn;
  if (kind == ModelKind::kFfnn)
    validateConfig(m.ffnn);
  else
    validateConfig(m.gpt);
  torch::NoGradGuard no_grad;
  const double proj_std = 0.02 / std::sqrt(2.0 * std::max(1, m.gpt.n_layer));
  for (const TensorSpec& s : specsOf(kind, m.gpt, ffnn)) {
    if (startsWith(s.name, "norm.")) continue;
    std::vector<int64_t> sizes(s.shape.begin(), s.shape.end());
    torch::Tensor t;
    if (kind == ModelKind::kFfnn) {
      // torch.nn.Linear's default: U(-1/sqrt(in), 1/sqrt(in)) for weight and bias.
      const std::string layer = s.name.substr(0, s.name.rfind('.'));
      const TensorSpec* w = nullptr;
      for (const TensorSpec& o : expectedFfnnTensors(ffnn))
        if (o.name == layer + ".weight") w = &o;
      const double bound = 1.0 / std::sqrt(static_cast<double>(w->shape[1]));
      t = torch::empty(sizes, torch::kFloat32).uniform_(-bound, bound);
    } else if (isLayerNorm(s.name)) {
      t = endsWith(s.name, ".weight") ? torch::ones(sizes) : torch::zeros(sizes);
    } else if (endsWith(s.name, ".bias")) {
      t = torch::zeros(sizes);
    } else if (endsWith(s.name, "attn.proj.weight") || endsWith(s.name, "mlp.proj.weight")) {
      t = torch::randn(sizes) * proj_std;  // GPT-2's scaled init of residual projections
    } else {
      t = torch::randn(sizes) * 0.02;
    }
    m.names.push_back(s.name);
    m.params[s.name] = t.to(torch::kFloat32).set_requires_grad(true);
  }
  const int in = kind == ModelKind::kFfnn ? m.ffnn.input_dim : unmaskedFeatures(m.gpt);
  const int out = kind == ModelKind::kFfnn ? m.ffnn.output_dim : m.gpt.output_dim;
  m.input_mean = torch::zeros({in});
  m.input_std = torch::ones({in});
  m.output_mean = torch::zeros({out});
  m.output_std = torch::ones({out});
  return m;
}

TorchModel TorchModel::fromWeights(const WeightsFile& w) {
  validateTensors(w, "weights");
  TorchModel m;
  m.kind = w.kind;
  m.gpt = w.gpt;
  m.ffnn = w.ffnn;
  for (const NamedTensor& t : w.tensors) {
    torch::Tensor v = fromData(t.data, t.shape);
    if (t.name == "norm.input_mean")
      m.input_mean = v;
    else if (t.name == "norm.input_std")
      m.input_std = v;
    else if (t.name == "norm.output_mean")
      m.output_mean = v;
    else if (t.name == "norm.output_std")
      m.output_std = v;
    else {
      m.names.push_back(t.name);
      m.params[t.name] = v.set_requires_grad(true);
    }
  }
  return m;
}

WeightsFile TorchModel::toWeights() const {
  WeightsFile w;
  w.kind = kind;
  w.gpt = gpt;
  w.ffnn = ffnn;
  for (const TensorSpec& s : specsOf(kind, gpt, ffnn)) {
    if (s.name == "norm.input_mean")
      w.tensors.push_back(toNamed(s.name, input_mean));
    else if (s.name == "norm.input_std")
      w.tensors.push_back(toNamed(s.name, input_std));
    else if (s.name == "norm.output_mean")
      w.tensors.push_back(toNamed(s.name, output_mean));
    else if (s.name == "norm.output_std")
      w.tensors.push_back(toNamed(s.name, output_std));
    else {
      auto it = params.find(s.name);
      if (it == params.end()) throw std::runtime_error("export: the model has no tensor " + s.name);
      w.tensors.push_back(toNamed(s.name, it->second));
    }
  }
  validateTensors(w, "export");
  return w;
}

std::vector<torch::Tensor> TorchModel::parameters() const {
  std::vector<torch::Tensor> out;
  for (const auto& n : names) out.push_back(params.at(n));
  return out;
}
std::vector<torch::Tensor> TorchModel::decayParameters() const {
  std::vector<torch::Tensor> out;
  for (const auto& n : names)
    if (params.at(n).dim() == 2 && n != "pos_emb") out.push_back(params.at(n));
  return out;
}
std::vector<torch::Tensor> TorchModel::noDecayParameters() const {
  std::vector<torch::Tensor> out;
  for (const auto& n : names)
    if (!(params.at(n).dim() == 2 && n != "pos_emb")) out.push_back(params.at(n));
  return out;
}
int64_t TorchModel::parameterCount() const {
  int64_t n = 0;
  for (const auto& kv : params) n += kv.second.numel();
  return n;
}

torch::Tensor TorchModel::normaliseInputs(const torch::Tensor& raw) const {
  if (kind == ModelKind::kFfnn) return (raw - input_mean) / input_std;
  const int64_t f = unmaskedFeatures(gpt);
  torch::Tensor head = (raw.narrow(-1, 0, f) - input_mean) / input_std;
  return torch::cat({head, torch::zeros_like(raw.narrow(-1, f, raw.size(-1) - f))}, -1);
}
torch::Tensor TorchModel::normaliseTargets(const torch::Tensor& raw) const { return (raw - output_mean) / output_std; }
torch::Tensor TorchModel::denormaliseOutputs(const torch::Tensor& y) const { return y * output_std + output_mean; }

torch::Tensor TorchModel::forward(const torch::Tensor& x) const {
  namespace F = torch::nn::functional;
  auto P = [&](const std::string& n) -> const torch::Tensor& { return params.at(n); };
  if (kind == ModelKind::kFfnn) {
    torch::Tensor h = x;
    for (int k = 0; k < ffnn.hidden_layers; ++k) {
      const std::string l = "fc." + std::to_string(k);
      h = torch::relu(torch::linear(h, P(l + ".weight"), P(l + ".bias")));
    }
    const std::string l = "fc." + std::to_string(ffnn.hidden_layers);
    return torch::linear(h, P(l + ".weight"), P(l + ".bias"));
  }
  const int64_t B = x.size(0), T = x.size(1), d = gpt.n_embd, H = gpt.n_head, hd = d / H;
  if (kind == ModelKind::kGptWindow && T > gpt.block_size)
    throw std::runtime_error("window model: sequence longer than block_size");
  torch::Tensor h = torch::linear(x, P("tok_emb.weight"), P("tok_emb.bias"));
  if (kind == ModelKind::kGptWindow) h = h + P("pos_emb").narrow(0, 0, T);
  // Additive attention bias [1 or H, T, T]: causal (window) or banded causal + ALiBi (stream).
  torch::Tensor i = torch::arange(T).unsqueeze(1), j = torch::arange(T).unsqueeze(0);
  torch::Tensor dist = (i - j).to(torch::kFloat32);
  torch::Tensor allowed = j <= i;
  if (kind == ModelKind::kGptStream) allowed = allowed & ((i - j) < gpt.block_size);
  const float neg_inf = -std::numeric_limits<float>::infinity();
  torch::Tensor bias;
  if (kind == ModelKind::kGptStream) {
    std::vector<float> slopes(H);
    for (int64_t k = 0; k < H; ++k)
      slopes[k] = static_cast<float>(alibiSlope(static_cast<int>(k), static_cast<int>(H)));
    torch::Tensor m = torch::tensor(slopes).view({H, 1, 1});
    bias = torch::where(allowed.unsqueeze(0), -m * dist.unsqueeze(0), torch::full({1, 1, 1}, neg_inf));
  } else {
    bias = torch::where(allowed, torch::zeros({T, T}), torch::full({T, T}, neg_inf)).unsqueeze(0);
  }
  const double scale = 1.0 / std::sqrt(static_cast<double>(hd));
  for (int l = 0; l < gpt.n_layer; ++l) {
    const std::string b = "blocks." + std::to_string(l) + ".";
    torch::Tensor a = torch::layer_norm(h, {d}, P(b + "ln1.weight"), P(b + "ln1.bias"), 1e-5);
    torch::Tensor qkv = torch::linear(a, P(b + "attn.qkv.weight"), P(b + "attn.qkv.bias"));
    auto parts = qkv.split(d, -1);
    torch::Tensor q = parts[0].view({B, T, H, hd}).transpose(1, 2);
    torch::Tensor k = parts[1].view({B, T, H, hd}).transpose(1, 2);
    torch::Tensor v = parts[2].view({B, T, H, hd}).transpose(1, 2);
    torch::Tensor att = torch::matmul(q, k.transpose(-2, -1)) * scale + bias;
    att = torch::softmax(att, -1);
    torch::Tensor y = torch::matmul(att, v).transpose(1, 2).contiguous().view({B, T, d});
    h = h + torch::linear(y, P(b + "attn.proj.weight"), P(b + "attn.proj.bias"));
    a = torch::layer_norm(h, {d}, P(b + "ln2.weight"), P(b + "ln2.bias"), 1e-5);
    torch::Tensor f = torch::gelu(torch::linear(a, P(b + "mlp.fc.weight"), P(b + "mlp.fc.bias")));
    h = h + torch::linear(f, P(b + "mlp.proj.weight"), P(b + "mlp.proj.bias"));
  }
  h = torch::layer_norm(h, {d}, P("ln_f.weight"), P("ln_f.bias"), 1e-5);
  return torch::linear(h, P("head.weight"), P("head.bias"));
}

std::vector<float> torchForward(const WeightsFile& w, const std::vector<float>& raw_inputs, int rows) {
  torch::NoGradGuard no_grad;
  TorchModel m = TorchModel::fromWeights(w);
  const int64_t cols = w.kind == ModelKind::kFfnn ? w.ffnn.input_dim : w.gpt.token_dim;
  if (static_cast<int64_t>(raw_inputs.size()) != rows * cols)
    throw std::invalid_argument("torchForward: bad input size");
  torch::Tensor x = torch::from_blob(const_cast<float*>(raw_inputs.data()), {rows, cols}, torch::kFloat32).clone();
  if (w.kind != ModelKind::kFfnn) x = x.unsqueeze(0);
  torch::Tensor y = m.denormaliseOutputs(m.forward(m.normaliseInputs(x))).contiguous().view({-1});
  return std::vector<float>(y.data_ptr<float>(), y.data_ptr<float>() + y.numel());
}

}  // namespace trainer
}  // namespace kt_inverse
