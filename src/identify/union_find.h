// Disjoint sets of names: the query's own individuals merged when their
// photos match each other (two track ids of one zebra after a track loss).
#ifndef DOAC_IDENTIFY_UNION_FIND_H_
#define DOAC_IDENTIFY_UNION_FIND_H_

#include <map>
#include <string>
#include <vector>

namespace doac {

class UnionFind {
 public:
  // Adds `name` as its own set (nothing when it is known).
  void Add(const std::string& name);
  // Merges the sets of `a` and `b` (adding them when new).
  void Union(const std::string& a, const std::string& b);
  // The set's representative: its smallest name.
  std::string Find(const std::string& name);
  // Every set, each sorted, sets in the order of their smallest names.
  std::vector<std::vector<std::string>> Sets();

 private:
  std::map<std::string, std::string> parent_;
};

}  // namespace doac

#endif  // DOAC_IDENTIFY_UNION_FIND_H_
