// The pair refinement of the link hierarchy: which node pairs of the cluster tree get a link.
#pragma once

#include <functional>
#include <vector>

#include "radiosity/link_oracle.hpp"

namespace relrad {

class ClusterTree;

/// A pair of cluster-tree nodes (a may equal b: a node with itself).
struct Pair {
  int a, b;
};

/// Children pairs of p for a split action, into out; returns how many (0-3).
int children(const ClusterTree& tree, Pair p, PairAction action, Pair* out);

/// Breadth-first refinement from the frontier (the root's self-link first); returns the linked
/// pairs in a fixed order (each round's pairs in the order of their parents). Each round
/// classifies in parallel, counts every pair's outputs, and writes them at prefix-sum offsets
/// in parallel, so the result is the same for any thread count. check (if set) is called from
/// this thread after every round with the pairs held so far (linked plus still to refine), a
/// lower bound of the links to come while pairs are still being split: a memory guard that
/// throws stops the refinement before it has allocated more.
std::vector<Pair> refine_pairs(const ClusterTree& tree, const LinkOracle& oracle,
                               std::vector<Pair> frontier,
                               const std::function<void(long long pairs)>& check = {});

}  // namespace relrad
