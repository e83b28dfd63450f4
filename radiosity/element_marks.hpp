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
std::vector<unsigned char> mark_radiosity_jumps(const PatchMesh& mesh,
                                                std::span<const double> radiosity,
                                                double threshold, double min_diagonal_m);

}  // namespace relrad
