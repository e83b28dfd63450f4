#include "radiosity/hierarchy.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "mesh/patch_mesh.hpp"
#include "mesh/ray_engine.hpp"
#include "radiosity/class_shares.hpp"
#include "radiosity/cluster_tree.hpp"
#include "radiosity/form_factor.hpp"
#include "radiosity/link_oracle.hpp"
#include "radiosity/link_sampler.hpp"
#include "radiosity/pair_refinement.hpp"

namespace relrad {

namespace {

using Clock = std::chrono::steady_clock;
using link_build::Candidate;
using link_build::pair_key;
using link_build::Sampler;
using link_build::Weights;


struct HalfLink {
  int receiver, source;
  float factor;
  float seen;  // LinkSet::source_seen of the link
};

constexpr int kShareSlots = max_class_share_floats;

// LinkSet::visible of a candidate with `blocked` of its cast rays blocked (its cached value's
// when it took one).
unsigned char visible_of(const Candidate& c, int blocked) {
  if (c.cached >= 0.0) return c.cached_visible;
  if (c.count <= 0) return 255;
  return static_cast<unsigned char>(std::lround(255.0 * (c.count - blocked) / c.count));
}

/// One batch of shadow rays: k slots per candidate, compacted into the dense buffer that is
/// cast. Reused by every block: fresh 40 MB buffers per block cost more in construction and
/// first-touch page faults than the link sampling itself.
struct RayBatch {
  std::vector<Ray> slots, rays;
  std::vector<Weights> slot_g, g;
  std::vector<unsigned char> hit;
};

struct Scratch {
  RayBatch first, penumbra_batch;
  std::vector<Weights> t;
  // Per candidate, with LinkOptions::patch_radiosity: the earlier radiosity at the source ends
  // of its first unblocked rays, weighted as they weigh in t (W m^-2; -1 with none), both
  // directions. Taken before penumbra rays change t.
  std::vector<Weights> seen;
  // Per candidate kShareSlots floats: the parts of its unblocked transport leaving or reaching
  // each class of its per-class ends (a's classes, then b's), each end's summing to 1.
  std::vector<float> shares;
  std::vector<float> pool;  // every linked pair's shares, appended block after block
  // Per linked pair (half-links 2p: a <- b and 2p + 1: b <- a), its shares' place in pool or -1.
  std::vector<long long> pair_pool;
  std::vector<unsigned char> pair_visible;  // per linked pair: its links' LinkSet::visible
  std::vector<int> blocked;
  std::vector<unsigned char> resplit;
  std::vector<unsigned char> redraw;  // per candidate: kept by the visibility test, cast again
  std::vector<unsigned char> heavy;  // per candidate: LinkOptions::heavy_link_rays' choice
  // The candidates cast again (penumbra or redrawn; copies, in candidate order), their index in
  // the block, and what their second rays gave.
  std::vector<Candidate> extra;
  std::vector<std::size_t> partial;
  std::vector<Weights> extra_t, extra_seen;
  std::vector<int> extra_blocked;
  std::vector<float> extra_shares;
  std::vector<std::size_t> at;
  std::vector<long long> pool_at;  // per candidate: its shares' place in pool, or -1
};

/// A candidate's class shares (class_shares.hpp) from its cast rays, weighted (g.ab + g.ba) / 2:
/// the two directions share one split.
struct ClassShareSource {
  const PatchMesh& mesh;
  const ClusterTree& tree;
  void shares(const Candidate& c, const RayBatch& batch, float* out) const {
    split_by_class(mesh, tree, c.a, c.b, std::span(&batch.rays[c.first], c.count),
                   std::span(&batch.hit[c.first], c.count),
                   [&](int r) { return 0.5 * (batch.g[c.first + r].ab + batch.g[c.first + r].ba); },
                   out);
  }
};

/// Samples k rays for every candidate that has no cached value (Sampler pass), casts them in
/// one parallel batch and writes per candidate the summed weights of its unblocked rays (t),
/// the number blocked and, given patch_b (per patch, W m^-2), the mean of the radiosity of the
/// patch each unblocked ray leaves from in each direction, weighted as in t (seen; -1 when
/// no ray is unblocked). Every parallel step writes fixed positions: deterministic.
void cast_candidates(const Sampler& sampler, const RayEngine& engine, std::vector<Candidate>& cands,
                     int k, int pass, RayBatch& batch, std::vector<Weights>& t,
                     std::vector<int>& blocked, LinkSet& links,
                     const ClassShareSource* classes = nullptr,
                     std::vector<float>* shares = nullptr, std::span<const double> patch_b = {},
                     std::vector<Weights>* seen = nullptr) {
  const std::size_t n = cands.size(), slots = n * static_cast<std::size_t>(k);
  if (batch.slots.size() < slots) {
    batch.slots.resize(slots);
    batch.slot_g.resize(slots);
    batch.rays.resize(slots);
    batch.g.resize(slots);
    batch.hit.resize(slots);
  }
  if (t.size() < n) t.resize(n);
  if (blocked.size() < n) blocked.resize(n);
  const bool weigh = seen && !patch_b.empty();
  if (weigh && seen->size() < n) seen->resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c)
      if (cands[c].cached < 0.0) sampler.sample(cands[c], &batch.slots[c * k], &batch.slot_g[c * k], k, pass);
  });
  long long total = 0;
  for (Candidate& c : cands) {
    c.first = total;
    total += c.count;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c)
      for (int j = 0; j < cands[c].count; ++j) {
        batch.rays[cands[c].first + j] = batch.slots[c * k + j];
        batch.g[cands[c].first + j] = batch.slot_g[c * k + j];
      }
  });
  const auto t_vis = Clock::now();
  tbb::parallel_for(tbb::blocked_range<long long>(0, total, 1024), [&](const tbb::blocked_range<long long>& r) {
    engine.occluded(std::span<const Ray>(&batch.rays[r.begin()], r.size()),
                    std::span<unsigned char>(&batch.hit[r.begin()], r.size()));
  });
  links.visibility_seconds += std::chrono::duration<double>(Clock::now() - t_vis).count();
  links.rays += total;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      Weights sum, weighted;
      int hits = 0;
      for (int j = 0; j < cands[c].count; ++j) {
        const long long r = cands[c].first + j;
        if (batch.hit[r]) {
          ++hits;
          continue;
        }
        sum.ab += batch.g[r].ab;
        sum.ba += batch.g[r].ba;
        if (weigh) {  // a ray runs from a's patch (ignore0) to b's (ignore1)
          weighted.ab += batch.g[r].ab * patch_b[batch.rays[r].ignore1];
          weighted.ba += batch.g[r].ba * patch_b[batch.rays[r].ignore0];
        }
      }
      t[c] = sum;
      blocked[c] = hits;
      if (weigh)
        (*seen)[c] = {sum.ab > 0.0 ? weighted.ab / sum.ab : -1.0,
                      sum.ba > 0.0 ? weighted.ba / sum.ba : -1.0};
      if (shares) classes->shares(cands[c], batch, &(*shares)[c * kShareSlots]);
    }
  });
}

/// Copies the block's candidates for which take(c) holds into scratch.extra, their indices into
/// scratch.partial; false when there are none.
template <typename Take>
bool gather_again(const std::vector<Candidate>& block, Scratch& scratch, Take take) {
  scratch.partial.clear();
  scratch.extra.clear();
  for (std::size_t c = 0; c < block.size(); ++c)
    if (take(c)) {
      scratch.partial.push_back(c);
      scratch.extra.push_back(block[c]);
    }
  return !scratch.extra.empty();
}

/// More rays: every candidate for which take(c) holds gets `extra` more rays from another
/// stream; its t becomes the mean over all k_total + extra rays (each batch's weights are
/// normalised to its own count).
template <typename Take>
void add_rays(const Sampler& sampler, const RayEngine& engine, const std::vector<Candidate>& block,
              int k_total, int extra, LinkSet& links, Scratch& scratch, Take take) {
  if (extra <= 0 || !gather_again(block, scratch, take)) return;
  cast_candidates(sampler, engine, scratch.extra, extra, 1, scratch.penumbra_batch,
                  scratch.extra_t, scratch.extra_blocked, links);
  const double w1 = static_cast<double>(k_total) / (k_total + extra), w2 = 1.0 - w1;
  for (std::size_t i = 0; i < scratch.partial.size(); ++i) {
    Weights& t = scratch.t[scratch.partial[i]];
    t = {w1 * t.ab + w2 * scratch.extra_t[i].ab, w1 * t.ba + w2 * scratch.extra_t[i].ba};
  }
}

/// Heavy rays (LinkOptions::heavy_link_rays) for the candidates marked heavy, then penumbra
/// rays for the others whose first rays were partly blocked and that are not split for their
/// visibility. The two sets are disjoint, so that each mean is over its own rays.
void add_more_rays(const Sampler& sampler, const RayEngine& engine,
                   const std::vector<Candidate>& block, int k_total, const LinkOptions& options,
                   LinkSet& links, Scratch& scratch) {
  add_rays(sampler, engine, block, k_total, options.heavy_link_rays, links, scratch,
           [&](std::size_t c) { return scratch.heavy[c] != 0; });
  add_rays(sampler, engine, block, k_total, options.penumbra_rays, links, scratch,
           [&](std::size_t c) {
             return block[c].cached < 0.0 && !scratch.resplit[c] && !scratch.heavy[c] &&
                    scratch.blocked[c] > 0 && scratch.blocked[c] < block[c].count;
           });
}

/// The candidates that the visibility test could have split but kept (their first rays all
/// blocked, all unblocked or none cast) take fresh rays from another stream for every estimate (t,
/// blocked, class shares, seen radiosity). Keeping the test's own rays would bias the kept
/// links: a link whose true visibility is 0.8 is kept at 1 whenever its 4 rays all pass
/// (probability about 0.4), and split otherwise, so that its expected estimate exceeds 0.8;
/// a closed box gained 0.4-0.8% of its power at visibility_epsilon 0.01.
void redraw_kept(const Sampler& sampler, const RayEngine& engine, const ClusterTree& tree,
                 std::vector<Candidate>& block, int k_total, LinkSet& links, Scratch& scratch,
                 const ClassShareSource& classes, std::span<const double> patch_b) {
  if (!gather_again(block, scratch, [&](std::size_t c) { return scratch.redraw[c] != 0; })) return;
  const std::size_t m = scratch.extra.size();
  std::vector<float>& shares = scratch.extra_shares;
  std::vector<Weights>& seen = scratch.extra_seen;
  if (shares.size() < m * kShareSlots) shares.resize(m * kShareSlots);
  cast_candidates(sampler, engine, scratch.extra, k_total, 2, scratch.penumbra_batch,
                  scratch.extra_t, scratch.extra_blocked, links, &classes, &shares, patch_b,
                  &seen);
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t c = scratch.partial[i];
    scratch.t[c] = scratch.extra_t[i];
    scratch.blocked[c] = scratch.extra_blocked[i];
    block[c].count = scratch.extra[i].count;
    const int floats = class_share_count(tree, block[c].a, block[c].b);
    std::copy_n(&shares[i * kShareSlots], floats, &scratch.shares[c * kShareSlots]);
    if (!patch_b.empty()) scratch.seen[c] = seen[i];
  }
}

/// Rays for a block of candidates, cast in one parallel batch; appends the two directed links
/// of every pair with a nonzero form factor. Every parallel step writes fixed positions.
void finish_block(const Sampler& sampler, const RayEngine& engine, const ClusterTree& tree,
                  std::vector<Candidate>& block, int k_total, std::vector<HalfLink>& out,
                  LinkSet& links, Scratch& scratch,
                  bool keep, std::vector<PairCache::Entry>& cache,
                  const LinkOracle& oracle, double visibility_limit, std::vector<Pair>& again,
                  const LinkOptions& options, const ClassShareSource& classes) {
  const std::span<const double> patch_b = options.patch_radiosity;
  const double heavy_limit = options.heavy_link_factor * options.epsilon * options.b_reference;
  const std::size_t n = block.size();
  if (scratch.shares.size() < n * kShareSlots) scratch.shares.resize(n * kShareSlots);
  cast_candidates(sampler, engine, block, k_total, 0, scratch.first, scratch.t, scratch.blocked,
                  links, &classes, &scratch.shares, patch_b, &scratch.seen);
  if (scratch.resplit.size() < n) scratch.resplit.resize(n);
  if (scratch.redraw.size() < n) scratch.redraw.resize(n);
  if (scratch.heavy.size() < n) scratch.heavy.resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t c = r.begin(); c != r.end(); ++c) {
                        scratch.resplit[c] = 0;
                        scratch.redraw[c] = 0;
                        scratch.heavy[c] = 0;
                        if (block[c].cached >= 0.0) {
                          scratch.t[c] = {block[c].cached, block[c].cached};
                          continue;
                        }
                        const int blocked = scratch.blocked[c];
                        const bool cluster = !(tree.node(block[c].a).leaf() &&
                                               tree.node(block[c].b).leaf());
                        // Chosen by the oracle's estimate alone, never by these rays: a
                        // choice by their outcome would bias the mean (penumbra_rays).
                        scratch.heavy[c] = options.heavy_link_rays > 0 && !cluster &&
                                           block[c].count > 0 &&
                                           oracle.pair_error(block[c].a, block[c].b) > heavy_limit;
                        // Whatever its first rays: a test that skipped pairs whose rays all
                        // fell on back-facing patches (count 0, common at per-class ends)
                        // kept them at 0 while the rest took fresh rays, which lost their
                        // share of the light (0.4% of a furnace's irradiance).
                        const bool tested =
                            visibility_limit > 0.0 && cluster &&
                            oracle.pair_error(block[c].a, block[c].b) > visibility_limit;
                        const bool partial = blocked > 0 && blocked < block[c].count;
                        scratch.resplit[c] = tested && partial;
                        scratch.redraw[c] = tested && !partial;
                      }
                    });
  redraw_kept(sampler, engine, tree, block, k_total, links, scratch, classes, patch_b);
  add_more_rays(sampler, engine, block, k_total, options, links, scratch);
  // Output slots: two half-links per pair with a nonzero form factor, in candidate order.
  const std::size_t base = out.size(), cache_base = cache.size();
  std::size_t count = 0;
  scratch.at.resize(n);
  scratch.pool_at.resize(n);
  long long pooled = static_cast<long long>(scratch.pool.size());
  for (std::size_t c = 0; c < n; ++c) {
    scratch.at[c] = count;
    if (scratch.resplit[c]) again.push_back({block[c].a, block[c].b});
    const bool linked = !scratch.resplit[c] && (scratch.t[c].ab > 0.0 || scratch.t[c].ba > 0.0);
    count += linked ? 2 : 0;
    const int floats = linked ? class_share_count(tree, block[c].a, block[c].b) : 0;
    scratch.pool_at[c] = floats > 0 ? pooled : -1;
    pooled += floats;
    links.reused_pairs += block[c].cached >= 0.0 ? 1 : 0;
  }
  scratch.pool.resize(pooled);
  using Range = tbb::blocked_range<std::size_t>;
  tbb::parallel_for(Range(0, n, 1024), [&](const Range& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      if (scratch.pool_at[c] < 0) continue;
      const int floats = class_share_count(tree, block[c].a, block[c].b);
      std::copy_n(&scratch.shares[c * kShareSlots], floats, &scratch.pool[scratch.pool_at[c]]);
    }
  });
  out.resize(base + count);
  scratch.pair_pool.resize((base + count) / 2, -1);
  scratch.pair_visible.resize((base + count) / 2, 255);
  if (keep) cache.resize(cache_base + n);
  links.leaf_links += tbb::parallel_reduce(  // an integer sum: any order gives the same
      tbb::blocked_range<std::size_t>(0, n, 1024), 0LL,
      [&](const tbb::blocked_range<std::size_t>& r, long long leaves) {
        for (std::size_t c = r.begin(); c != r.end(); ++c) {
          const Weights t = scratch.t[c];
          const unsigned char visible = visible_of(block[c], scratch.blocked[c]);
          // A pair split for its visibility is cached as unknown (-1), so that a later build
          // that links it again casts its rays again and splits it again.
          if (keep)
            cache[cache_base + c] = {pair_key(block[c].a, block[c].b),
                                     scratch.resplit[c] ? -1.0 : t.ab, visible};
          if (scratch.resplit[c] || (t.ab <= 0.0 && t.ba <= 0.0)) continue;
          const ClusterNode& a = tree.node(block[c].a);
          const ClusterNode& b = tree.node(block[c].b);
          // What a cluster source's rays saw (LinkSet::source_seen); -1 for a patch source.
          const bool weighed = !patch_b.empty() && block[c].cached < 0.0;
          const float seen_b = weighed && !b.leaf() ? static_cast<float>(scratch.seen[c].ab) : -1.0f;
          const float seen_a = weighed && !a.leaf() ? static_cast<float>(scratch.seen[c].ba) : -1.0f;
          out[base + scratch.at[c]] = {block[c].a, block[c].b, static_cast<float>(b.area * t.ab),
                                       seen_b};
          out[base + scratch.at[c] + 1] = {block[c].b, block[c].a,
                                           static_cast<float>(a.area * t.ba), seen_a};
          scratch.pair_pool[(base + scratch.at[c]) / 2] = scratch.pool_at[c];
          scratch.pair_visible[(base + scratch.at[c]) / 2] = visible;
          leaves += a.leaf() && b.leaf() ? 2 : 0;
        }
        return leaves;
      },
      std::plus<long long>());
}

}  // namespace

const PairCache::Entry* PairCache::find(int a, int b) const {
  const std::uint64_t k = pair_key(a, b);
  const auto it = std::lower_bound(entries.begin(), entries.end(), k,
                                   [](const Entry& e, std::uint64_t v) { return e.key < v; });
  return it != entries.end() && it->key == k ? &*it : nullptr;
}

std::vector<long long> links_per_patch(const ClusterTree& tree, const LinkSet& links) {
  const int nodes = tree.node_count();
  // Pre-order: a parent comes before its children, so one sweep sums down every path.
  std::vector<long long> path(nodes, 0);
  std::vector<long long> out(tree.order().size(), 0);
  for (int n = 0; n < nodes && n + 1 < static_cast<int>(links.offsets.size()); ++n) {
    path[n] += links.offsets[n + 1] - links.offsets[n];
    const ClusterNode& node = tree.node(n);
    if (node.leaf()) {
      out[node.patch] = path[n];
      continue;
    }
    for (int c : node.child) path[c] = path[n];
  }
  return out;
}

LinkSet build_links(const PatchMesh& mesh, const ClusterTree& tree, const RayEngine& engine,
                    const LinkOptions& options, const std::function<void(double)>& progress) {
  const auto t0 = Clock::now();
  LinkSet links;
  const int nodes = tree.node_count();
  links.offsets.assign(nodes + 1, 0);
  if (nodes == 0) return links;
  const LinkOracle oracle(tree, options);
  std::vector<Pair> pairs = refine_pairs(tree, oracle, {{0, 0}}, options.check_links);
  if (progress) progress(0.1);

  const Sampler sampler(mesh, tree, options);
  const ClassShareSource classes{mesh, tree};
  const int k_total = std::max(1, options.shadow_rays);
  // Blocks bound the ray buffers (about 5 MB each: written and read again while still in
  // cache) and pace the progress report.
  const std::size_t block_size = std::max<std::size_t>(4096, (1u << 17) / k_total);
  std::vector<HalfLink> half;
  half.reserve(2 * pairs.size());
  std::vector<Candidate> block;
  Scratch scratch;
  if (options.keep_pairs) links.pairs.entries.reserve(pairs.size());
  const double visibility_limit = options.visibility_epsilon * options.b_reference;
  for (int round = 0; !pairs.empty(); ++round) {
    std::vector<Pair> again;
    const double limit = round < options.visibility_rounds ? visibility_limit : 0.0;
    for (std::size_t start = 0; start < pairs.size(); start += block_size) {
      const std::size_t end = std::min(pairs.size(), start + block_size);
      block.clear();
      block.resize(end - start);
      tbb::parallel_for(tbb::blocked_range<std::size_t>(start, end, 1024),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t k = r.begin(); k != r.end(); ++k) {
                            const Pair p = pairs[k];
                            // A cached value is unweighted: with radiosity weights only leaf
                            // pairs (weight 1 at both ends) may take it.
                            // Per-class ends take their class shares from the pair's rays.
                            const bool reusable =
                                options.reuse && class_share_count(tree, p.a, p.b) == 0 &&
                                (options.patch_radiosity.empty() ||
                                 (tree.node(p.a).leaf() && tree.node(p.b).leaf()));
                            const PairCache::Entry* e = reusable ? options.reuse->find(p.a, p.b) : nullptr;
                            block[k - start] = {p.a, p.b, 0, 0, e ? e->value : -1.0,
                                                e ? e->visible : static_cast<unsigned char>(255)};
                          }
                        });
      finish_block(sampler, engine, tree, block, k_total, half, links, scratch,
                   options.keep_pairs, links.pairs.entries, oracle, limit, again, options,
                   classes);
      if (progress && round == 0) progress(0.1 + 0.9 * static_cast<double>(end) / pairs.size());
    }
    // Pairs split for their visibility go back through the oracle as their children.
    std::vector<Pair> frontier;
    for (const Pair& p : again) {
      Pair c[3];
      const int m = children(tree, p, oracle.split_action(p.a, p.b), c);
      frontier.insert(frontier.end(), c, c + m);
    }
    links.visibility_splits += static_cast<long long>(again.size());
    pairs = frontier.empty() ? std::vector<Pair>{} : refine_pairs(tree, oracle, std::move(frontier), options.check_links);
  }

  // Keys are unique, so the sorted order (and the cache) is independent of the thread count.
  tbb::parallel_sort(links.pairs.entries.begin(), links.pairs.entries.end(),
                     [](const auto& x, const auto& y) { return x.key < y.key; });
  // Group by receiver node: a stable counting sort keeps the deterministic order. A fixed
  // number of chunks (not threads) count and scatter in parallel; slots run receiver-major,
  // then chunk, then position, exactly the serial stable order.
  constexpr int chunks = 16;
  const std::size_t chunk = (half.size() + chunks - 1) / chunks;
  std::vector<long long> slot(static_cast<std::size_t>(chunks) * nodes, 0);
  const auto chunk_range = [&](int c) {
    return std::pair{std::min(half.size(), c * chunk), std::min(half.size(), (c + 1) * chunk)};
  };
  tbb::parallel_for(0, chunks, [&](int c) {
    const auto [lo, hi] = chunk_range(c);
    long long* count = &slot[static_cast<std::size_t>(c) * nodes];
    for (std::size_t k = lo; k < hi; ++k) ++count[half[k].receiver];
  });
  long long running = 0;
  for (int r = 0; r < nodes; ++r) {
    links.offsets[r] = running;
    for (int c = 0; c < chunks; ++c) {
      const long long m = slot[static_cast<std::size_t>(c) * nodes + r];
      slot[static_cast<std::size_t>(c) * nodes + r] = running;
      running += m;
    }
  }
  links.offsets[nodes] = running;
  links.source.resize(half.size());
  links.factor.resize(half.size());
  links.direction.resize(half.size());
  links.visible.resize(half.size());
  if (!options.patch_radiosity.empty()) links.source_seen.resize(half.size());
  std::vector<long long> half_of(half.size());  // per link: its half-link
  tbb::parallel_for(0, chunks, [&](int c) {
    const auto [lo, hi] = chunk_range(c);
    long long* cursor = &slot[static_cast<std::size_t>(c) * nodes];
    for (std::size_t k = lo; k < hi; ++k) {
      const long long at = cursor[half[k].receiver]++;
      links.source[at] = half[k].source;
      links.factor[at] = half[k].factor;
      links.visible[at] = scratch.pair_visible[k / 2];
      if (!links.source_seen.empty()) links.source_seen[at] = half[k].seen;
      half_of[at] = static_cast<long long>(k);
    }
  });
  gather_class_shares(tree, half_of, scratch.pair_pool, scratch.pool, links);
  tbb::parallel_for(tbb::blocked_range<int>(0, nodes, 256), [&](const tbb::blocked_range<int>& r) {
    for (int n = r.begin(); n != r.end(); ++n)
      for (long long k = links.offsets[n]; k < links.offsets[n + 1]; ++k)
        links.direction[k] =
            (tree.node(n).center - tree.node(links.source[k]).center).normalized().cast<float>();
  });
  links.total_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return links;
}

}  // namespace relrad
