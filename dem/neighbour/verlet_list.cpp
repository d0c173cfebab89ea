#include "dem/neighbour/verlet_list.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <omp.h>

namespace calbench::dem::neighbour {
namespace {

// Cells of side >= the largest interaction distance, so a sphere's neighbours lie in the 27
// cells around it. Spheres are bucketed by a counting sort, and each slot keeps a copy of its
// sphere's position and radius, so a search streams through contiguous memory: the three cells
// ix-1..ix+1 of one (iy, iz) row are one contiguous run of slots (9 runs per sphere, not 27
// cells of indices pointing anywhere into the position array).
struct CellGrid {
  struct Slot {
    Vec3 position;
    double radius;
    std::uint32_t index;
  };
  Vec3 origin;
  double inverse_size;
  long nx, ny, nz;
  std::vector<std::uint32_t> cell_start;
  std::vector<Slot> slots;

  CellGrid(const std::vector<Vec3>& x, const std::vector<double>& radius, double cell_size) {
    Vec3 lo = x[0], hi = x[0];
    for (const auto& p : x) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    // Bound the number of cells by a few per sphere, in case one sphere flew far away.
    const double volume_cells = ((hi - lo).array() / cell_size + 1.0).prod();
    const double limit = 8.0 * static_cast<double>(x.size()) + 64.0;
    if (volume_cells > limit) cell_size *= std::cbrt(volume_cells / limit);
    origin = lo;
    inverse_size = 1.0 / cell_size;
    nx = static_cast<long>((hi.x() - lo.x()) * inverse_size) + 1;
    ny = static_cast<long>((hi.y() - lo.y()) * inverse_size) + 1;
    nz = static_cast<long>((hi.z() - lo.z()) * inverse_size) + 1;
    std::vector<std::uint32_t> cell_of(x.size());
    cell_start.assign(static_cast<std::size_t>(nx * ny * nz) + 1, 0);
    for (std::size_t i = 0; i < x.size(); ++i) {
      cell_of[i] = static_cast<std::uint32_t>(index(coordinate(x[i], 0), coordinate(x[i], 1), coordinate(x[i], 2)));
      ++cell_start[cell_of[i] + 1];
    }
    std::partial_sum(cell_start.begin(), cell_start.end(), cell_start.begin());
    slots.resize(x.size());
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < x.size(); ++i)
      slots[fill[cell_of[i]]++] = {x[i], radius[i], static_cast<std::uint32_t>(i)};
  }
  long coordinate(const Vec3& p, int axis) const {
    const long n = axis == 0 ? nx : axis == 1 ? ny : nz;
    return std::clamp(static_cast<long>((p[axis] - origin[axis]) * inverse_size), 0L, n - 1);
  }
  long index(long ix, long iy, long iz) const { return (iz * ny + iy) * nx + ix; }

  /// Calls f(slot) for every sphere in the 27 cells around p whose index is at least `first`.
  /// The counting sort keeps each cell's slots in index order, so the lower ones are skipped by a
  /// binary search per cell instead of being visited: a clump's sphere skips its own clump-mates
  /// (contiguous indices) and everything below it, which for a stalk of hundreds of 1-2 mm spheres
  /// in cells of 4 mm is most of what the 27 cells hold.
  template <class F>
  void for_each_near(const Vec3& p, std::uint32_t first, F&& f) const {
    const long cx = coordinate(p, 0), cy = coordinate(p, 1), cz = coordinate(p, 2);
    const long x0 = std::max(cx - 1, 0L), x1 = std::min(cx + 1, nx - 1);
    const auto below = [first](const Slot& s) { return s.index < first; };
    for (long iz = std::max(cz - 1, 0L); iz <= std::min(cz + 1, nz - 1); ++iz)
      for (long iy = std::max(cy - 1, 0L); iy <= std::min(cy + 1, ny - 1); ++iy)
        for (long ix = x0; ix <= x1; ++ix) {
          const auto begin = slots.begin() + cell_start[index(ix, iy, iz)];
          const auto end = slots.begin() + cell_start[index(ix, iy, iz) + 1];
          for (auto k = std::partition_point(begin, end, below); k != end; ++k) f(*k);
        }
  }
};

}  // namespace

bool ExcludedPairs::contains(std::size_t i, std::uint32_t j) const {
  if (i + 1 >= offsets.size()) return false;
  return std::binary_search(partners.begin() + offsets[i], partners.begin() + offsets[i + 1], j);
}

void VerletList::build(const std::vector<Vec3>& position, const std::vector<double>& radius,
                       const std::vector<int>& body, const std::vector<char>& fixed, double skin, int threads,
                       const ExcludedPairs* excluded) {
  const std::size_t n = position.size();
  skin_ = skin;
  ++builds_;
  // One pass over the grid (each thread lists its contiguous block of rows into its own buffer),
  // then the rows are copied into place: the distance tests are done once, not once to count and
  // again to fill. The rows come out sorted, so the list is the same whatever the thread count.
  std::vector<std::uint32_t> offsets(n + 1, 0);
  std::vector<std::uint32_t> neighbours;
  const int team = n > 4096 ? threads : 1;
  std::vector<std::vector<std::uint32_t>> local(static_cast<std::size_t>(team));
  if (n > 0) {
    const double max_radius = *std::max_element(radius.begin(), radius.end());
    const CellGrid grid(position, radius, 2.0 * max_radius + skin);
    // Clump-mates, pairs of fixed spheres and excluded (bonded) pairs are rare: test them only
    // when there are any.
    const bool any_special = excluded != nullptr || std::any_of(body.begin(), body.end(), [](int b) { return b >= 0; }) ||
                             std::any_of(fixed.begin(), fixed.end(), [](char f) { return f != 0; });
    // Past the end of each sphere's run of clump-mates (a clump's spheres have contiguous indices):
    // the half list's partners j > i that are not of i's clump start there.
    std::vector<std::uint32_t> run_end(n);
    for (std::size_t i = n; i-- > 0;)
      run_end[i] = static_cast<std::uint32_t>(i + 1 < n && body[i] >= 0 && body[i + 1] == body[i] ? run_end[i + 1] : i + 1);
#pragma omp parallel num_threads(team)
    {
      const std::size_t t = static_cast<std::size_t>(omp_get_thread_num()), parts = local.size();
      std::vector<std::uint32_t>& rows = local[t];
      rows.reserve(8 * (n / parts + 1));
      for (std::size_t i = n * t / parts; i < n * (t + 1) / parts; ++i) {
        const Vec3 xi = position[i];
        const double ri = radius[i];
        const std::size_t row_start = rows.size();
        grid.for_each_near(xi, run_end[i], [&](const CellGrid::Slot& slot) {
          const std::uint32_t j = slot.index;
          const double reach = ri + slot.radius + skin;
          if (!((xi - slot.position).squaredNorm() < reach * reach)) return;
          if (any_special && ((body[i] >= 0 && body[i] == body[j]) || (fixed[i] && fixed[j]) ||
                              (excluded && excluded->contains(i, j))))
            return;
          rows.push_back(j);
        });
        std::sort(rows.begin() + static_cast<std::ptrdiff_t>(row_start), rows.end());
        offsets[i + 1] = static_cast<std::uint32_t>(rows.size() - row_start);
      }
    }
    std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
    neighbours.resize(offsets[n]);
  }
  // Copy the rows into place and carry the history of pairs that were listed before (rows are
  // sorted, so a merge finds them). Every carried history is copied, even an untouched one, whose
  // zeros may be -0.0: the checkpoint then stays the same to the byte as before this pass was fused.
  std::vector<contact::ContactHistory> history(neighbours.size());
  std::vector<std::uint8_t> touching(neighbours.size(), 0);
  const std::size_t old_rows = offsets_.size() - 1;
#pragma omp parallel num_threads(team)
  {
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num()), parts = local.size();
    const std::size_t first = n * t / parts, last = n * (t + 1) / parts;
    if (first < last) std::copy(local[t].begin(), local[t].end(), neighbours.begin() + offsets[first]);
    for (std::size_t i = first; i < std::min(last, old_rows); ++i) {
      std::uint32_t a = offsets_[i];
      const std::uint32_t a_end = offsets_[i + 1];
      for (std::uint32_t k = offsets[i]; k < offsets[i + 1] && a < a_end; ++k) {
        while (a < a_end && neighbours_[a] < neighbours[k]) ++a;
        if (a < a_end && neighbours_[a] == neighbours[k]) {
          history[k] = history_[a];
          touching[k] = !history[k].tangential_displacement.isZero(0.0) || !history[k].rolling_spring_torque.isZero(0.0);
        }
      }
    }
  }
  reference_ = position;
  offsets_ = std::move(offsets);
  neighbours_ = std::move(neighbours);
  history_ = std::move(history);
  touching_ = std::move(touching);
  weigh_rows(radius, team);
}

void VerletList::weigh_rows(const std::vector<double>& radius, int threads) {
  const std::size_t n = offsets_.size() - 1;
  work_prefix_.assign(1, 0);
  if (reference_.size() != n || radius.size() != n) return;
  work_prefix_.resize(n + 1);
#pragma omp parallel for schedule(static) num_threads(threads) if (n > 4096)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t work = offsets_[i + 1] > offsets_[i] ? 7 : 1;
    for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k) {
      const std::uint32_t j = neighbours_[k];
      const double reach = radius[i] + radius[j];
      work += (reference_[i] - reference_[j]).squaredNorm() < reach * reach ? 28 : 4;
    }
    work_prefix_[i + 1] = work;
  }
  std::partial_sum(work_prefix_.begin(), work_prefix_.end(), work_prefix_.begin());
}

std::pair<std::size_t, std::size_t> VerletList::rows_for(int part, int parts) const {
  const std::size_t n = offsets_.size() - 1;
  auto bound = [&](int p) -> std::size_t {
    if (p <= 0) return 0;
    if (p >= parts) return n;
    if (work_prefix_.size() != n + 1) return n * static_cast<std::size_t>(p) / static_cast<std::size_t>(parts);
    const std::uint64_t target = work_prefix_[n] * static_cast<std::uint64_t>(p) / static_cast<std::uint64_t>(parts);
    return static_cast<std::size_t>(std::lower_bound(work_prefix_.begin(), work_prefix_.end(), target) -
                                    work_prefix_.begin());
  };
  return {std::min(bound(part), n), std::min(bound(part + 1), n)};
}

void VerletList::touching_from_history() {
  touching_.resize(history_.size());
  for (std::size_t k = 0; k < history_.size(); ++k)
    touching_[k] = !history_[k].tangential_displacement.isZero(0.0) || !history_[k].rolling_spring_torque.isZero(0.0);
}

bool VerletList::needs_rebuild(const std::vector<Vec3>& position, int threads) const {
  if (reference_.size() != position.size()) return true;
  const double limit_sq = 0.25 * skin_ * skin_;
  const std::size_t n = position.size();
  bool moved = false;
#pragma omp parallel for schedule(static) reduction(|| : moved) num_threads(threads) if (n > 4096)
  for (std::size_t i = 0; i < n; ++i) moved = moved || (position[i] - reference_[i]).squaredNorm() > limit_sq;
  return moved;
}

void VerletList::permute(const std::vector<std::uint32_t>& old_to_new) {
  const std::size_t n = offsets_.size() - 1;
  struct Entry {
    std::uint32_t i, j;
    contact::ContactHistory history;
  };
  std::vector<Entry> entries;
  entries.reserve(neighbours_.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k) {
      const std::uint32_t a = old_to_new[i], b = old_to_new[neighbours_[k]];
      entries.push_back({std::min(a, b), std::max(a, b), history_[k]});
    }
  std::sort(entries.begin(), entries.end(), [](const Entry& x, const Entry& y) { return x.i != y.i ? x.i < y.i : x.j < y.j; });
  std::vector<std::uint32_t> offsets(n + 1, 0);
  for (const auto& e : entries) ++offsets[e.i + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  for (std::size_t k = 0; k < entries.size(); ++k) {
    neighbours_[k] = entries[k].j;
    history_[k] = entries[k].history;
  }
  touching_from_history();
  offsets_ = std::move(offsets);
  if (!reference_.empty()) {
    std::vector<Vec3> reference(n);
    for (std::size_t i = 0; i < n; ++i) reference[old_to_new[i]] = reference_[i];
    reference_ = std::move(reference);
  }
}

void VerletList::remap(const std::vector<long>& old_to_new) {
  std::size_t n_new = 0;
  for (long m : old_to_new) n_new += m >= 0;
  std::vector<std::uint32_t> offsets(n_new + 1, 0);
  std::vector<std::uint32_t> neighbours;
  std::vector<contact::ContactHistory> history;
  std::vector<Vec3> reference(n_new);
  for (std::size_t i = 0; i + 1 < offsets_.size(); ++i) {
    if (old_to_new[i] < 0) continue;
    const std::size_t row = static_cast<std::size_t>(old_to_new[i]);
    if (!reference_.empty()) reference[row] = reference_[i];
    for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k) {
      const long j = old_to_new[neighbours_[k]];
      if (j < 0) continue;
      neighbours.push_back(static_cast<std::uint32_t>(j));
      history.push_back(history_[k]);
    }
    offsets[row + 1] = static_cast<std::uint32_t>(neighbours.size());
  }
  offsets_ = std::move(offsets);
  neighbours_ = std::move(neighbours);
  history_ = std::move(history);
  touching_from_history();
  if (!reference_.empty()) reference_ = std::move(reference);
}

}  // namespace calbench::dem::neighbour
