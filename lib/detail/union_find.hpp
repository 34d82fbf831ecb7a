#pragma once
/// \file union_find.hpp
/// Private: union-find (path halving) whose root is always the smallest element of its class,
/// so the representative of a class does not depend on the order of the unions (repair's
/// patches and components, the writer's chart classes).

#include <cstddef>
#include <numeric>
#include <vector>

namespace diskify::detail {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a < b)
      parent_[b] = a;
    else if (b < a)
      parent_[a] = b;
  }

 private:
  std::vector<int> parent_;
};

}  // namespace diskify::detail
