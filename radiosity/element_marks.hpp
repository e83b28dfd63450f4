// Which elements to split after a solve: an a-posteriori estimate of the error of the
// piecewise-constant radiosity, from the jumps between neighbouring elements.
#pragma once

#include <span>
#include <vector>

namespace relrad {

class PatchMesh;

/// Marks (1) every element whose radiosity differs from that of a neighbour across a shared
/// edge by more than threshold (radiosity summed over bins, W m^-2), unless its bounding-box
/// diagonal is below min_diagonal_m (m). A constant element's error is about half the jump to
/// its neighbours (Cohen et al. 1986's adaptive subdivision), so marking large jumps puts
/// elements where the light varies (shadow edges, contacts, near lamps) and leaves smooth
/// regions alone. Neighbours meet only within a surface and never across a crease.
/// within (per face, or empty): an estimate of the radiosity's variation across the face
/// itself (W m^-2, e.g. reflectance x irradiance gradient x diagonal); a face is also marked
/// when it exceeds threshold, so a smooth falloff over a surface of one or two elements, whose
/// neighbours show no jump, is still resolved.
/// reference_area_m2 > 0: the jump of a face of area A counts x sqrt(A / reference_area_m2),
/// as a constant element's share of the area-weighted L2 error is about its jump x sqrt(A):
/// a leg's contact of a few cm^2 is not split for the jump that splits a floor's element.
/// The mark is the number of times to split the face, 1 to max_levels: a split in four halves
/// a face's diagonal and, for a smooth variation, its jump, so its area-weighted jump falls
/// about 4x per split; a face is split l times when its jump exceeds threshold x 4^(l-1), as
/// far as min_diagonal_m allows. A shadow across a 0.24 m window reveal whose jump is 10x the
/// threshold then reaches its 2 cm scale in two rounds instead of four.
std::vector<unsigned char> mark_radiosity_jumps(const PatchMesh& mesh,
                                                std::span<const double> radiosity,
                                                double threshold, double min_diagonal_m,
                                                std::span<const double> within = {},
                                                double reference_area_m2 = 0.0,
                                                int max_levels = 1);

/// Per face, the variation of its reflected radiosity across it, W m^-2 (the `within` of the
/// marks above): reflectance[f] x the larger of gradient[f] (W m^-3) x its bounding-box
/// diagonal (m), a smooth falloff, and penumbra[f] (W m^-2), the irradiance its partly visible
/// links would bring unoccluded, which a shadow edge across it takes away from part of it.
/// Either span may be empty (that estimate is left out); empty result when both are.
std::vector<double> variation_across(const PatchMesh& mesh, std::span<const double> gradient,
                                     std::span<const double> penumbra,
                                     std::span<const double> reflectance);

}  // namespace relrad
