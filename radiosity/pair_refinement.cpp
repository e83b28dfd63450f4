#include "radiosity/pair_refinement.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "radiosity/cluster_tree.hpp"

namespace relrad {

int children(const ClusterTree& tree, Pair p, PairAction action, Pair* out) {
  const ClusterNode& a = tree.node(p.a);
  switch (action) {
    case PairAction::split_a:
      out[0] = {a.child[0], p.b};
      out[1] = {a.child[1], p.b};
      return 2;
    case PairAction::split_b: {
      const ClusterNode& b = tree.node(p.b);
      out[0] = {p.a, b.child[0]};
      out[1] = {p.a, b.child[1]};
      return 2;
    }
    case PairAction::split_self:
      out[0] = {a.child[0], a.child[0]};
      out[1] = {a.child[1], a.child[1]};
      out[2] = {a.child[0], a.child[1]};
      return 3;
    default: return 0;
  }
}

std::vector<Pair> refine_pairs(const ClusterTree& tree, const LinkOracle& oracle,
                               std::vector<Pair> frontier,
                               const std::function<void(long long pairs)>& check) {
  std::vector<Pair> next, linked;
  std::vector<PairAction> action;
  std::vector<long long> at;  // per frontier pair: first output slot in next
  while (!frontier.empty()) {
    const std::size_t n = frontier.size();
    action.resize(n);
    at.resize(n + 1);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t k = r.begin(); k != r.end(); ++k)
                          action[k] = oracle.classify(frontier[k].a, frontier[k].b);
                      });
    long long total = 0;
    for (std::size_t k = 0; k < n; ++k) {
      at[k] = total;
      if (action[k] == PairAction::link) linked.push_back(frontier[k]);
      total += action[k] == PairAction::split_self ? 3
               : action[k] == PairAction::split_a || action[k] == PairAction::split_b ? 2
                                                                                      : 0;
    }
    next.resize(total);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t k = r.begin(); k != r.end(); ++k)
                          // data() + offset, not &next[...]: a linked or dropped pair's
                          // slot may be one past the end, or next empty (UBSan).
                          children(tree, frontier[k], action[k], next.data() + at[k]);
                      });
    frontier.swap(next);
    if (check) check(static_cast<long long>(linked.size() + frontier.size()));
  }
  return linked;
}

}  // namespace relrad
