#include "perception/checkpoint.h"

#include <torch/serialize.h>

#include <algorithm>
#include <map>
#include <regex>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"

namespace doac {
namespace {

using TensorMap = std::map<std::string, torch::Tensor>;

std::string FirstLine(const std::string& s) {
  const auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

std::string ShapeStr(c10::IntArrayRef shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

// Every tensor under string keys, nested dicts joined with '.'.
void Flatten(const c10::impl::GenericDict& dict, const std::string& prefix, TensorMap* out) {
  for (const auto& e : dict) {
    if (!e.key().isString()) continue;
    const std::string key = prefix + e.key().toStringRef();
    if (e.value().isTensor()) {
      (*out)[key] = e.value().toTensor();
    } else if (e.value().isGenericDict()) {
      Flatten(e.value().toGenericDict(), key + ".", out);
    }
  }
}

const c10::IValue* Find(const c10::impl::GenericDict& dict, const std::string& key) {
  auto it = dict.find(c10::IValue(key));
  return it == dict.end() ? nullptr : &it->value();
}

// Class names from "class_names" / "classes" (list of strings) or
// "class_to_idx" / "idx_to_class" (dicts).
std::vector<std::string> ClassNames(const c10::impl::GenericDict& dict, const std::string& path) {
  for (const char* key : {"class_names", "classes"}) {
    const c10::IValue* v = Find(dict, key);
    if (!v) continue;
    if (!v->isList()) throw Error(path + ": " + key + ": not a list of strings");
    std::vector<std::string> names;
    for (const c10::IValue& s : v->toListRef()) {
      if (!s.isString()) throw Error(path + ": " + key + ": not a list of strings");
      names.push_back(s.toStringRef());
    }
    return names;
  }
  std::map<int64_t, std::string> by_index;
  auto parse_index = [&](const c10::IValue& v, const std::string& key) -> int64_t {
    if (v.isInt()) return v.toInt();
    if (v.isString()) {
      try {
        return std::stoll(v.toStringRef());
      } catch (const std::exception&) {
      }
    }
    throw Error(path + ": " + key + ": class indices must be integers");
  };
  if (const c10::IValue* v = Find(dict, "class_to_idx"); v && v->isGenericDict()) {
    for (const auto& e : v->toGenericDict()) {
      if (!e.key().isString()) throw Error(path + ": class_to_idx: keys must be strings");
      by_index[parse_index(e.value(), "class_to_idx")] = e.key().toStringRef();
    }
  } else if (const c10::IValue* v = Find(dict, "idx_to_class"); v && v->isGenericDict()) {
    for (const auto& e : v->toGenericDict()) {
      if (!e.value().isString()) throw Error(path + ": idx_to_class: values must be strings");
      by_index[parse_index(e.key(), "idx_to_class")] = e.value().toStringRef();
    }
  }
  std::vector<std::string> names;
  for (const auto& [i, name] : by_index) {
    if (i != static_cast<int64_t>(names.size())) {
      throw Error(path + ": class indices are not 0.." + std::to_string(by_index.size() - 1));
    }
    names.push_back(name);
  }
  return names;
}

class TensorSource {
 public:
  TensorSource(const TensorMap& t, const std::string& path) : t_(t), path_(path) {}

  bool Has(const std::string& key) const { return t_.count(key) > 0; }

  // The tensor at `key` as float32, checked against `shape`.
  torch::Tensor Take(const std::string& key, c10::IntArrayRef shape) {
    auto it = t_.find(key);
    if (it == t_.end()) throw Error(path_ + ": missing tensor " + key);
    const torch::Tensor& t = it->second;
    if (t.sizes() != shape) {
      throw Error(path_ + ": " + key + ": shape " + ShapeStr(t.sizes()) + ", expected " +
                  ShapeStr(shape));
    }
    if (!t.is_floating_point()) throw Error(path_ + ": " + key + ": not a floating-point tensor");
    used_.insert(key);
    return t.to(torch::kFloat32).contiguous();
  }
  const torch::Tensor& Peek(const std::string& key) const { return t_.at(key); }
  bool Used(const std::string& key) const { return used_.count(key) > 0; }
  const TensorMap& all() const { return t_; }

 private:
  const TensorMap& t_;
  std::string path_;
  std::set<std::string> used_;
};

// The backbone prefix: whatever stands before "patch_embed.proj.weight".
std::string BackbonePrefix(const TensorMap& t, const std::string& path) {
  static const std::string kAnchor = "patch_embed.proj.weight";
  std::vector<std::string> found;
  for (const auto& [key, _] : t) {
    if (key.size() >= kAnchor.size() &&
        key.compare(key.size() - kAnchor.size(), kAnchor.size(), kAnchor) == 0) {
      const std::string p = key.substr(0, key.size() - kAnchor.size());
      if (p.empty() || p.back() == '.') found.push_back(p);
    }
  }
  if (found.empty()) {
    throw Error(path + ": no DINOv2 backbone (no tensor named [prefix.]" + kAnchor + ")");
  }
  if (found.size() > 1) {
    throw Error(path + ": two backbones (" + found[0] + kAnchor + " and " + found[1] + kAnchor +
                ")");
  }
  return found[0];
}

void ReadBackbone(TensorSource& src, const std::string& bp, const std::string& path,
                  VitWeights* w) {
  const torch::Tensor& pw = src.Peek(bp + "patch_embed.proj.weight");
  const int64_t d = pw.dim() == 4 ? pw.size(0) : -1;
  VitSize size;
  if (d == 384) {
    size = VitSize::kSmall;
  } else if (d == 768) {
    size = VitSize::kBase;
  } else if (d == 1024) {
    size = VitSize::kLarge;
  } else {
    throw Error(path + ": " + bp + "patch_embed.proj.weight: shape " + ShapeStr(pw.sizes()) +
                ", expected [384|768|1024, 3, 14, 14]");
  }
  if (src.Has(bp + "register_tokens")) {
    throw Error(path + ": " + bp + "register_tokens: DINOv2 with registers is not supported");
  }
  int depth = 0;
  while (src.Has(bp + "blocks." + std::to_string(depth) + ".norm1.weight")) ++depth;
  if (depth == 0) throw Error(path + ": missing tensor " + bp + "blocks.0.norm1.weight");
  w->config = VitConfigFor(size, depth);
  const int64_t m = w->config.mlp_dim;
  w->patch_w = src.Take(bp + "patch_embed.proj.weight", {d, 3, 14, 14});
  w->patch_b = src.Take(bp + "patch_embed.proj.bias", {d});
  w->cls_token = src.Take(bp + "cls_token", {1, 1, d});
  if (!src.Has(bp + "pos_embed")) throw Error(path + ": missing tensor " + bp + "pos_embed");
  const torch::Tensor& pe = src.Peek(bp + "pos_embed");
  const int64_t positions = pe.dim() == 3 ? pe.size(1) - 1 : 0;
  const int64_t g = static_cast<int64_t>(std::lround(std::sqrt(static_cast<double>(positions))));
  if (g < 1 || g * g != positions) {
    throw Error(path + ": " + bp + "pos_embed: shape " + ShapeStr(pe.sizes()) +
                ", expected [1, 1 + G*G, " + std::to_string(d) + "]");
  }
  w->config.pos_grid = static_cast<int>(g);
  w->pos_embed = src.Take(bp + "pos_embed", {1, 1 + g * g, d});
  for (int i = 0; i < depth; ++i) {
    const std::string p = bp + "blocks." + std::to_string(i) + ".";
    VitBlock b;
    b.norm1_w = src.Take(p + "norm1.weight", {d});
    b.norm1_b = src.Take(p + "norm1.bias", {d});
    b.qkv_w = src.Take(p + "attn.qkv.weight", {3 * d, d});
    b.qkv_b = src.Take(p + "attn.qkv.bias", {3 * d});
    b.proj_w = src.Take(p + "attn.proj.weight", {d, d});
    b.proj_b = src.Take(p + "attn.proj.bias", {d});
    b.ls1 = src.Take(p + "ls1.gamma", {d});
    b.norm2_w = src.Take(p + "norm2.weight", {d});
    b.norm2_b = src.Take(p + "norm2.bias", {d});
    b.fc1_w = src.Take(p + "mlp.fc1.weight", {m, d});
    b.fc1_b = src.Take(p + "mlp.fc1.bias", {m});
    b.fc2_w = src.Take(p + "mlp.fc2.weight", {d, m});
    b.fc2_b = src.Take(p + "mlp.fc2.bias", {d});
    b.ls2 = src.Take(p + "ls2.gamma", {d});
    w->blocks.push_back(std::move(b));
  }
  w->norm_w = src.Take(bp + "norm.weight", {d});
  w->norm_b = src.Take(bp + "norm.bias", {d});
}

// Numbered head layers: prefix -> index -> has weight.
struct HeadGroup {
  std::string prefix;
  std::map<int, std::string> layers;  // index -> "<prefix><index>."
};

// Finds the head among the tensors the backbone did not use. Returns its
// prefix ("" when there is none).
std::string ReadHead(TensorSource& src, int64_t d, const std::string& path, VitWeights* w) {
  static const std::regex kNumbered(R"(^(.*?)(\d+)\.weight$)");
  std::map<std::string, HeadGroup> groups;
  std::vector<std::string> single;  // "<x>." with a 2-D "<x>.weight" [K, d]
  for (const auto& [key, t] : src.all()) {
    if (src.Used(key)) continue;
    std::smatch m;
    if (std::regex_match(key, m, kNumbered) && (m[1].str().empty() || m[1].str().back() == '.')) {
      HeadGroup& g = groups[m[1].str()];
      g.prefix = m[1].str();
      g.layers[std::stoi(m[2].str())] = m[1].str() + m[2].str() + ".";
    } else if (key.size() > 7 && key.compare(key.size() - 7, 7, ".weight") == 0 && t.dim() == 2 &&
               t.size(1) == d) {
      single.push_back(key.substr(0, key.size() - 6));
    }
  }
  // Keep groups whose first layer takes the backbone's d features.
  std::vector<const HeadGroup*> heads;
  for (const auto& [_, g] : groups) {
    const torch::Tensor& first = src.Peek(g.layers.begin()->second + "weight");
    if ((first.dim() == 1 && first.size(0) == d) || (first.dim() == 2 && first.size(1) == d)) {
      heads.push_back(&g);
    }
  }
  if (heads.size() > 1) {
    throw Error(path + ": two candidate heads (" + heads[0]->prefix + "N and " + heads[1]->prefix +
                "N); keep one");
  }
  if (heads.empty()) {
    if (single.size() > 1) {
      throw Error(path + ": two candidate heads (" + single[0] + "weight and " + single[1] +
                  "weight); keep one");
    }
    if (single.empty()) return "";
    const std::string& p = single[0];
    const int64_t k = src.Peek(p + "weight").size(0);
    HeadLayer fc;
    fc.weight = src.Take(p + "weight", {k, d});
    fc.bias = src.Take(p + "bias", {k});
    w->head.push_back(fc);
    return p;
  }
  const HeadGroup& g = *heads[0];
  int64_t feat = d;
  for (auto it = g.layers.begin(); it != g.layers.end(); ++it) {
    const std::string& p = it->second;
    const torch::Tensor& wt = src.Peek(p + "weight");
    HeadLayer l;
    if (src.Has(p + "running_mean")) {
      throw Error(path + ": " + p + "running_mean: BatchNorm in the head is not supported");
    }
    if (wt.dim() == 1) {
      l.kind = HeadLayer::kLayerNorm;
      l.weight = src.Take(p + "weight", {feat});
      l.bias = src.Take(p + "bias", {feat});
    } else if (wt.dim() == 2) {
      l.kind = HeadLayer::kLinear;
      const int64_t out = wt.size(0);
      l.weight = src.Take(p + "weight", {out, feat});
      l.bias = src.Take(p + "bias", {out});
      auto next = std::next(it);
      // A gap in the numbering after a Linear holds its activation.
      l.activation_after = next != g.layers.end() && next->first > it->first + 1;
      feat = out;
    } else {
      throw Error(path + ": " + p + "weight: shape " + ShapeStr(wt.sizes()) +
                  ", expected a LayerNorm [F] or Linear [out, in] weight");
    }
    w->head.push_back(std::move(l));
  }
  if (w->head.back().kind != HeadLayer::kLinear) {
    throw Error(path + ": " + g.layers.rbegin()->second + "weight: the head must end in a Linear");
  }
  return g.prefix;
}

}  // namespace

VitCheckpoint LoadVitCheckpoint(const std::string& path) {
  c10::IValue root;
  try {
    root = torch::pickle_load(ReadFileBytes(path));
  } catch (const c10::Error& e) {
    throw Error(path + ": not a torch.save checkpoint of tensors and plain values (" +
                FirstLine(e.what_without_backtrace()) + ")");
  }
  if (!root.isGenericDict()) {
    throw Error(path + ": holds a " + root.tagKind() + ", expected a dict (a state dict)");
  }
  const c10::impl::GenericDict top = root.toGenericDict();
  c10::impl::GenericDict state = top;  // shares storage, no copy
  for (const char* key : {"model_state_dict", "state_dict", "model"}) {
    const c10::IValue* v = Find(top, key);
    if (v && v->isGenericDict()) {
      state = v->toGenericDict();
      break;
    }
  }
  TensorMap tensors;
  Flatten(state, "", &tensors);
  VitCheckpoint ck;
  TensorSource src(tensors, path);
  ck.backbone_prefix = BackbonePrefix(tensors, path);
  ReadBackbone(src, ck.backbone_prefix, path, &ck.weights);
  ck.head_prefix = ReadHead(src, ck.weights.config.embed_dim, path, &ck.weights);
  for (const c10::impl::GenericDict* d :
       {&top, static_cast<const c10::impl::GenericDict*>(&state)}) {
    if (ck.class_names.empty()) ck.class_names = ClassNames(*d, path);
    if (const c10::IValue* v = Find(*d, "head_activation"); v && v->isString()) {
      ck.weights.head_activation = ParseHeadActivation(v->toStringRef(), path);
    }
  }
  const int k = ck.weights.num_classes();
  if (!ck.class_names.empty() && k > 0 && static_cast<int>(ck.class_names.size()) != k) {
    throw Error(path + ": " + std::to_string(ck.class_names.size()) + " class names for " +
                std::to_string(k) + " logits");
  }
  ValidateVitWeights(ck.weights, path);
  return ck;
}

void SaveVitCheckpoint(const VitWeights& w, const std::string& path,
                       const CheckpointWriteOptions& opts) {
  ValidateVitWeights(w, path);
  c10::impl::GenericDict sd(c10::StringType::get(), c10::AnyType::get());
  const std::string bp = opts.key_prefix + opts.backbone_prefix;
  auto put = [&sd](const std::string& key, const torch::Tensor& t) {
    sd.insert(key, t.detach().contiguous());
  };
  put(bp + "cls_token", w.cls_token);
  put(bp + "pos_embed", w.pos_embed);
  put(bp + "mask_token", torch::zeros({1, w.config.embed_dim}));  // as in hub checkpoints
  put(bp + "patch_embed.proj.weight", w.patch_w);
  put(bp + "patch_embed.proj.bias", w.patch_b);
  for (size_t i = 0; i < w.blocks.size(); ++i) {
    const VitBlock& b = w.blocks[i];
    const std::string p = bp + "blocks." + std::to_string(i) + ".";
    put(p + "norm1.weight", b.norm1_w);
    put(p + "norm1.bias", b.norm1_b);
    put(p + "attn.qkv.weight", b.qkv_w);
    put(p + "attn.qkv.bias", b.qkv_b);
    put(p + "attn.proj.weight", b.proj_w);
    put(p + "attn.proj.bias", b.proj_b);
    put(p + "ls1.gamma", b.ls1);
    put(p + "norm2.weight", b.norm2_w);
    put(p + "norm2.bias", b.norm2_b);
    put(p + "mlp.fc1.weight", b.fc1_w);
    put(p + "mlp.fc1.bias", b.fc1_b);
    put(p + "mlp.fc2.weight", b.fc2_w);
    put(p + "mlp.fc2.bias", b.fc2_b);
    put(p + "ls2.gamma", b.ls2);
  }
  put(bp + "norm.weight", w.norm_w);
  put(bp + "norm.bias", w.norm_b);
  int index = 0;
  for (const HeadLayer& l : w.head) {
    const std::string p = opts.key_prefix + opts.head_prefix + std::to_string(index) + ".";
    put(p + "weight", l.weight);
    put(p + "bias", l.bias);
    index += l.activation_after ? 3 : 1;
  }
  c10::impl::GenericDict top(c10::StringType::get(), c10::AnyType::get());
  switch (opts.layout) {
    case CheckpointLayout::kFlat:
      top = sd;
      break;
    case CheckpointLayout::kModelStateDict:
      top.insert("model_state_dict", sd);
      top.insert("epoch", static_cast<int64_t>(1));
      break;
    case CheckpointLayout::kStateDict:
      top.insert("state_dict", sd);
      break;
    case CheckpointLayout::kModel:
      top.insert("model", sd);
      break;
  }
  if (!opts.class_names.empty())
    top.insert("class_names", c10::List<std::string>(opts.class_names));
  if (opts.write_head_activation) {
    top.insert("head_activation", HeadActivationName(w.head_activation));
  }
  std::vector<char> bytes;
  try {
    bytes = torch::pickle_save(c10::IValue(top));
  } catch (const c10::Error& e) {
    throw Error(path +
                ": cannot serialise the checkpoint: " + FirstLine(e.what_without_backtrace()));
  }
  WriteFileAtomic(path, std::string_view(bytes.data(), bytes.size()));
}

}  // namespace doac
