#include "identify/union_find.h"

namespace doac {

void UnionFind::Add(const std::string& name) { parent_.emplace(name, name); }

std::string UnionFind::Find(const std::string& name) {
  Add(name);
  std::string root = name;
  while (parent_[root] != root) root = parent_[root];
  for (std::string n = name; parent_[n] != root;) {  // path compression
    std::string next = parent_[n];
    parent_[n] = root;
    n = next;
  }
  return root;
}

void UnionFind::Union(const std::string& a, const std::string& b) {
  const std::string ra = Find(a), rb = Find(b);
  if (ra == rb) return;
  if (ra < rb) {
    parent_[rb] = ra;
  } else {
    parent_[ra] = rb;
  }
}

std::vector<std::vector<std::string>> UnionFind::Sets() {
  std::map<std::string, std::vector<std::string>> by_root;
  std::vector<std::string> names;
  for (const auto& [n, p] : parent_) names.push_back(n);
  for (const std::string& n : names) by_root[Find(n)].push_back(n);  // map order: sorted
  std::vector<std::vector<std::string>> out;
  for (auto& [r, v] : by_root) out.push_back(std::move(v));
  return out;
}

}  // namespace doac
