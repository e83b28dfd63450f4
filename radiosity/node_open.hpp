// Where a cluster's irradiance goes among its parts: each part's open fraction at the scale of
// the cluster that pushes the light down (LinkTransport's push).
#pragma once

#include <vector>

namespace relrad {

class ClusterTree;
struct RayReach;

/// How much of a cluster's light a part gets, against a fully open part, from the part of its
/// hemisphere (cosine-weighted, of what is not covered) that is open beyond the cluster's
/// scale: that part itself up to enclosed_below, 1 from open_above, linear between. Open on
/// half or more: a wall's foot, a room's corner or the floor beside a block sees up to half its
/// hemisphere end on the wall or block, whose own light reaches it through the same cluster's
/// links, so it counts as fully open, as before these weights. Enclosed: slots, the wall
/// behind a radiator or between cupboards, the inside of a shelf, 0.1-0.3 in the classroom.
inline constexpr double enclosed_below = 0.25, open_above = 0.5;
double enclosure_weight(double open);

/// Per cluster-tree node c, the area mean over its patches of the weight its parent p's push
/// gives them:
///   open(covered_m) x enclosure_weight(open(d) / open(covered_m)),
///   d = max(covered_m, scale x the radius of p),
/// open(x) the part of a patch's rays that travel farther than x m (RayReach). A link's source
/// lies about its receiver's size away or farther (the oracle splits nearer pairs), so what
/// ends within that distance blocks it: the wall behind a finned radiator gets the room's light
/// through the gaps between the fins, not as if they were not there. Scale 0 gives
/// open(covered_m), the former weight: only covering gaps and back sides close a part.
/// The root, which no node pushes to, takes its own radius.
std::vector<double> node_open_fractions(const ClusterTree& tree, const RayReach& reach,
                                        double covered_m, double scale);

/// Per node, how unevenly its push would share a far link's light among its patches: the
/// area-weighted mean absolute deviation of its leaves' weights (as above, at the node's own
/// scale) over their mean, in [0, 1]; 0 for a leaf.
std::vector<double> node_open_spread(const ClusterTree& tree, const RayReach& reach,
                                     double covered_m, double scale);

}  // namespace relrad
