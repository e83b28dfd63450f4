// The irradiance at an element's corners from its own patch-to-patch links: what the element
// mean hides of a source's falloff across it (the Cornell box's walls by the lamp, a desk's
// side under a luminaire), for what view shows between the elements.
#pragma once

#include <Eigen/Core>

namespace relrad {

class PatchMesh;
class ClusterTree;
struct LinkSet;

/// Links whose two patches' centroids lie nearer than this times the sum of their
/// bounding radii take no part: there the link's mean visibility says nothing about a corner
/// (a wall's foot beside the floor gets the floor's light at its corner unoccluded while the
/// room's light it loses there is a cluster link's average), and the point form factor of a
/// corner 1 mm before a large pane changes with which pane triangle lies under it. On the
/// measured Cornell box, 1x made what view shows worse than without corners (0.0116 against
/// 0.0102 at the example's settings), 1.5-3x better or the same on every row tried, 4x lost
/// half the gain at 3,000 uniform patches (0.0192 against 0.0161 at 2x).
inline constexpr double corner_gather_near_factor = 2.0;

/// (3 x faces) x bins, row 3 f + i for corner i of face f (its triangle's i-th vertex): the
/// change to face f's mean irradiance H_f (W m^-2 nm^-1) at that corner. Of f's links from
/// single patches p (not nearer than corner_gather_near_factor), the part they bring on the
/// mean, D = sum_l factor_l B_p, is shared among the corners as
/// E_i = sum_l visible_l F_i(l) B_p is: corner i gets D (3 E_i / (E_0 + E_1 + E_2) - 1),
/// F_i(l) the unoccluded point-to-triangle form factor from the corner to p and visible_l the
/// link's unblocked fraction of rays, per bin. The three changes sum to 0, so the corners'
/// mean stays H_f, and H_f plus a change is never negative. Links from clusters (sources
/// beyond a few receiver sizes, where the kernel is flat) and the light pushed down from f's
/// clusters change nothing. b: the radiosity the links gathered (patches x bins).
Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> corner_irradiance_change(
    const PatchMesh& mesh, const ClusterTree& tree, const LinkSet& links,
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& b);

}  // namespace relrad
