#include "radiosity/class_shares.hpp"

#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "radiosity/hierarchy.hpp"

namespace relrad {

int end_classes(const ClusterTree& tree, int n, int other) {
  return class_end(tree.node(n), tree.node(other)) ? static_cast<int>(tree.normal_classes(n).size())
                                                   : 0;
}

int class_share_count(const ClusterTree& tree, int a, int b) {
  return end_classes(tree, a, b) + end_classes(tree, b, a);
}

void gather_class_shares(const ClusterTree& tree, const std::vector<long long>& half_of,
                         const std::vector<long long>& pair_pool, const std::vector<float>& pool,
                         LinkSet& links) {
  const int nodes = tree.node_count();
  links.class_offsets.assign(nodes + 1, 0);
  for (int n = 0; n < nodes; ++n) {
    long long count = 0;
    for (long long l = links.offsets[n]; l < links.offsets[n + 1]; ++l)
      count += class_share_count(tree, n, links.source[l]);
    links.class_offsets[n + 1] = links.class_offsets[n] + count;
  }
  links.class_shares.assign(links.class_offsets[nodes], 0.0f);
  tbb::parallel_for(tbb::blocked_range<int>(0, nodes, 256), [&](const tbb::blocked_range<int>& r) {
    for (int n = r.begin(); n != r.end(); ++n) {
      long long at = links.class_offsets[n];
      for (long long l = links.offsets[n]; l < links.offsets[n + 1]; ++l) {
        const int s = links.source[l];
        const long long cs = end_classes(tree, s, n), cr = end_classes(tree, n, s);
        if (cs + cr == 0) continue;
        // The pair (a, b) stores a's shares, then b's; this link is a <- b or b <- a.
        const bool first = half_of[l] % 2 == 0;
        const long long at_pool = pair_pool[half_of[l] / 2];
        const float* source = &pool[at_pool + (first ? cr : 0)];
        const float* receiver = &pool[at_pool + (first ? 0 : cs)];
        std::copy_n(source, cs, &links.class_shares[at]);
        std::copy_n(receiver, cr, &links.class_shares[at + cs]);
        at += cs + cr;
      }
    }
  });
}

}  // namespace relrad
