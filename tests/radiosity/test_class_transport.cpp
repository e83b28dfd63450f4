// Clusters of a few orientations (a box) carried per normal class: the tree lists the classes,
// a link's light reaches each face by the face's share of the link with the link's power, the
// box shows a receiver each face's radiosity by its share, and the shares from a link's rays
// give nothing to faces no ray can reach (boxes' bottoms on the floor).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mesh/ray_engine.hpp"
#include "radiosity/class_transport.hpp"
#include "radiosity/cluster_tree.hpp"
#include "radiosity/hierarchy.hpp"
#include "radiosity/link_oracle.hpp"
#include "solver_scenes.hpp"

namespace relrad {
namespace {

using V = Eigen::Vector3d;

struct BoxTree {
  explicit BoxTree(TriMesh mesh) {
    std::vector<Surface> s;
    s.push_back(test::surface(std::move(mesh), 0, 0.25, "box"));
    scene = test::make_scene(std::move(s), {test::material(0.5)}, 1);
    const int n = scene.mesh.face_count();
    tree = std::make_unique<ClusterTree>(scene.mesh, std::vector<double>(n, 0.0),
                                         std::vector<double>(n, 0.5));
  }
  Scene scene;
  std::unique_ptr<ClusterTree> tree;
};

// Irradiance per patch (1 bin) after node 0 received `value` with the class shares of `share`
// (per normal of the box, by its index in the tree's list) and the classes were pushed down;
// flat nodes pass theirs to their children unchanged (no open fractions).
std::vector<double> received(const BoxTree& b, const std::vector<float>& share, float value) {
  const ClusterTree& tree = *b.tree;
  ClassTransport classes(tree, 1, {});
  classes.clear(0);
  std::vector<float> factor(classes.classes(0));
  classes.receiver_factors(0, share.data(), factor.data());
  classes.receive(0, factor.data(), &value);
  std::vector<float> h(tree.node_count(), 0.0f);
  std::vector<double> out(b.scene.mesh.face_count(), 0.0);
  for (int n = 0; n < tree.node_count(); ++n) {
    const ClusterNode& node = tree.node(n);
    if (node.leaf()) {
      out[node.patch] = h[n];
      continue;
    }
    for (int c : node.child) h[c] += h[n];
    if (classes.holds(n)) {
      float* const hc[2] = {&h[node.child[0]], &h[node.child[1]]};
      Eigen::Vector3d* const unused[2] = {nullptr, nullptr};
      classes.push(n, {}, hc, unused);  // no bin widths: uniformly within each class
    }
  }
  return out;
}

// Shares per class of the box's root: `top` to +z, `side` to +x, none to the rest.
std::vector<float> top_and_side(const ClusterTree& tree, float top, float side) {
  std::vector<float> share;
  for (const V& v : tree.normal_classes(0))
    share.push_back(v.z() > 0.5 ? top : v.x() > 0.5 ? side : 0.0f);
  return share;
}

TEST(ClusterTree, ABoxIsClassedBySixNormalsASphereIsNot) {
  const BoxTree box(make_box(V(0, 0, 0), V(1, 2, 3), false));
  EXPECT_TRUE(box.tree->node(0).per_class());
  EXPECT_EQ(box.tree->normal_classes(0).size(), 6u);
  for (int n = 0; n < box.tree->node_count(); ++n)
    if (box.tree->node(n).flat) {
      EXPECT_EQ(box.tree->normal_classes(n).size(), 1u);
    }
  const BoxTree ball(make_sphere(V(0, 0, 0), 1.0, 0.3, false));
  EXPECT_FALSE(ball.tree->node(0).classed);
  EXPECT_TRUE(ball.tree->normal_classes(0).empty());
}

TEST(ClassTransport, ALinksLightReachesEachClassByItsShareWithTheLinksPower) {
  const BoxTree b(make_box(V(0, 0, 0), V(1, 2, 3), false));
  const PatchMesh& mesh = b.scene.mesh;
  const float value = 1.0f;  // W m^-2 nm^-1 over the whole box, 22 m^2
  const std::vector<double> h = received(b, top_and_side(*b.tree, 0.75f, 0.25f), value);
  double power = 0.0;
  for (int f = 0; f < mesh.face_count(); ++f) {
    const V n = mesh.normal(f);
    // The top (2 m^2) takes 3/4 of the box's 22 W nm^-1, the +x side (6 m^2) 1/4.
    const double expected = n.z() > 0.5 ? 0.75 * 22 / 2 : n.x() > 0.5 ? 0.25 * 22 / 6 : 0.0;
    EXPECT_NEAR(h[f], expected, 1e-6 * 22) << f;  // float sums
    power += mesh.area(f) * h[f];
  }
  EXPECT_NEAR(power, 22.0 * value, 1e-5 * 22);
}

TEST(ClassTransport, ABoxShowsEachClassByItsShareOfTheLink) {
  const BoxTree b(make_box(V(0, 0, 0), V(1, 2, 3), false));
  const ClusterTree& tree = *b.tree;
  const PatchMesh& mesh = b.scene.mesh;
  // Radiosity 4 on the top, 1 on the +x side, 100 on the faces the link does not see.
  std::vector<float> node_b(tree.node_count(), 0.0f);
  const auto radiosity = [&](int f) {
    const V n = mesh.normal(f);
    return n.z() > 0.5 ? 4.0f : n.x() > 0.5 ? 1.0f : 100.0f;
  };
  ClassTransport classes(tree, 1, {});
  for (int n = tree.node_count() - 1; n >= 0; --n) {
    const ClusterNode& node = tree.node(n);
    if (node.flat) {
      node_b[n] = radiosity(tree.order()[node.first]);  // one face of the box: one value
      continue;
    }
    if (classes.holds(n)) classes.pull(n, node_b.data());
  }
  const std::vector<float> share = top_and_side(tree, 0.4f, 0.6f);
  std::vector<float> factor(classes.classes(0));
  classes.source_factors(0, share.data(), factor.data());
  float value = 0.0f;
  classes.radiate(0, factor.data(), 0.5f, &value);
  EXPECT_NEAR(value, 0.5 * (0.4 * 4.0 + 0.6 * 1.0), 1e-6);
}

// Boxes standing on a floor under a lamp: every link a box's cluster takes per class splits
// its transport by the classes its rays leave or reach. Nothing lies below the floor, so the
// boxes' bottoms (the only non-emitting faces turned down) get no share, and each end's
// shares sum to 1.
TEST(ClassShares, BoxBottomsOnTheFloorTakeNoPartOfAnyLink) {
  std::vector<Surface> s;
  s.push_back(test::surface(make_rectangle(V(0, 0, 0), V(4, 0, 0), V(0, 4, 0)), 0, 0.4, "floor"));
  for (int k = 0; k < 3; ++k)
    s.push_back(test::surface(make_box(V(0.5 + k, 1, 0), V(1.0 + k, 1.6, 0.7), false), 0, 0.2,
                              "box"));
  s.push_back(test::surface(make_rectangle(V(1.5, 1.5, 2.5), V(0, 1, 0), V(1, 0, 0)), 1, 0.5,
                            "lamp"));
  const Scene scene =
      test::make_scene(std::move(s), {test::material(0.5), test::material(0.0, 10.0)}, 1);
  const PatchMesh& mesh = scene.mesh;
  std::vector<double> emission(mesh.face_count(), 0.0), rho(mesh.face_count(), 0.5);
  for (int f = 0; f < mesh.face_count(); ++f)
    if (mesh.material(f) == 1) emission[f] = 10.0;
  const ClusterTree tree(mesh, emission, rho);
  const RayEngine engine(mesh);
  LinkOptions options;
  options.epsilon = 0.05;
  options.b_reference = 1.0;
  options.b_ambient = 0.5;
  const LinkSet links = build_links(mesh, tree, engine, options, {});
  int ends = 0;
  for (int n = 0; n < tree.node_count(); ++n) {
    long long at = links.class_offsets[n];
    for (long long l = links.offsets[n]; l < links.offsets[n + 1]; ++l) {
      for (const auto& [x, y] : {std::pair{links.source[l], n}, std::pair{n, links.source[l]}}) {
        if (!class_end(tree.node(x), tree.node(y))) continue;
        const auto normals = tree.normal_classes(x);
        double sum = 0.0;
        for (std::size_t j = 0; j < normals.size(); ++j) {
          const float share = links.class_shares[at + j];
          sum += share;
          if (normals[j].z() < -0.5) {
            EXPECT_EQ(share, 0.0f) << "node " << x;
          }
        }
        EXPECT_NEAR(sum, 1.0, 1e-5);  // float shares
        at += static_cast<long long>(normals.size());
        ++ends;
      }
    }
    EXPECT_EQ(at, links.class_offsets[n + 1]);
  }
  EXPECT_GT(ends, 50);  // the boxes' clusters did take links per class
}

}  // namespace
}  // namespace relrad
