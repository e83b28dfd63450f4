// The only translation unit instantiating CGAL's isotropic remeshing (see remesh.hpp).
#include "mesh/remesh.hpp"

#include <set>
#include <vector>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/boost/graph/graph_traits_TriMesh_ArrayKernelT.h>
#include <CGAL/boost/graph/properties_TriMesh_ArrayKernelT.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/property_map.h>

namespace relrad {

namespace PMP = CGAL::Polygon_mesh_processing;

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

/// Vertex point map in double precision. CGAL 5.5's own OpenMesh point map writes points back
/// through (float) casts (properties_OpenMesh.h, OM_point_pmap put), which moves boundary
/// vertices by ~1e-8 relative and breaks exact area preservation.
struct DoublePointMap {
  using key_type = boost::graph_traits<TriMesh>::vertex_descriptor;
  using value_type = Kernel::Point_3;
  using reference = value_type;
  using category = boost::read_write_property_map_tag;
  TriMesh* mesh = nullptr;

  friend value_type get(const DoublePointMap& map, key_type v) {
    const TriMesh::Point& p = map.mesh->point(v);
    return {p[0], p[1], p[2]};
  }
  friend void put(const DoublePointMap& map, key_type v, const value_type& p) {
    map.mesh->set_point(v, TriMesh::Point(p.x(), p.y(), p.z()));
  }
};

}  // namespace

void remesh_isotropic(TriMesh& mesh, double target_edge_m, double sharp_angle_deg,
                      int iterations) {
  using EdgeDescriptor = boost::graph_traits<TriMesh>::edge_descriptor;
  mesh.request_vertex_status();
  mesh.request_edge_status();
  mesh.request_halfedge_status();
  mesh.request_face_status();

  // A set-backed map: OpenMesh's bool properties are std::vector<bool>, which CGAL cannot
  // hand out references into.
  std::set<EdgeDescriptor> constrained_set;
  auto constrained = CGAL::make_boolean_property_map(constrained_set);
  const DoublePointMap points{&mesh};
  PMP::detect_sharp_edges(mesh, sharp_angle_deg, constrained,
                          CGAL::parameters::vertex_point_map(points));
  std::vector<EdgeDescriptor> constraints;
  for (EdgeDescriptor e : edges(mesh)) {
    if (CGAL::is_border(e, mesh)) put(constrained, e, true);
    if (get(constrained, e)) constraints.push_back(e);
  }
  // protect_constraints requires constrained edges no longer than 4/3 of the target; splitting
  // them exactly at the target keeps every new vertex on the original boundary/crease segment.
  PMP::split_long_edges(constraints, target_edge_m, mesh,
                        CGAL::parameters::edge_is_constrained_map(constrained).vertex_point_map(points));
  PMP::isotropic_remeshing(faces(mesh), target_edge_m, mesh,
                           CGAL::parameters::number_of_iterations(iterations)
                               .edge_is_constrained_map(constrained)
                               .protect_constraints(true)
                               .vertex_point_map(points));
  mesh.garbage_collection();
}

}  // namespace relrad
