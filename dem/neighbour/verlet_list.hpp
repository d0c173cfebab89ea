#pragma once
// Half Verlet list (each pair once, stored with its lower index) built from a cell grid, with
// the per-contact history carried over when the list is rebuilt. Rebuilt when some sphere has
// moved more than half the skin since the last build, so no pair can come into contact unseen.
#include <cstdint>
#include <utility>
#include <vector>

#include "dem/bytes.hpp"
#include "dem/contact/contact.hpp"
#include "dem/vector.hpp"

namespace calbench::dem::neighbour {

/// Pairs to leave out of the list besides those of one body (the intact bonds, whose force
/// replaces the contact law): row i of the CSR holds the partners j > i, ascending.
struct ExcludedPairs {
  std::vector<std::uint32_t> offsets{0}, partners;
  bool contains(std::size_t i, std::uint32_t j) const;  ///< i < j
};

class VerletList {
 public:
  /// Rebuilds from positions and radii; pairs of spheres of the same body (>= 0), pairs of two
  /// fixed spheres and the `excluded` pairs (if given) are left out. `history` entries of pairs
  /// present before and after are kept, new pairs start at zero.
  void build(const std::vector<Vec3>& position, const std::vector<double>& radius, const std::vector<int>& body,
             const std::vector<char>& fixed, double skin, int threads, const ExcludedPairs* excluded = nullptr);

  /// True when some sphere moved more than skin/2 since the last build (or the count changed).
  bool needs_rebuild(const std::vector<Vec3>& position, int threads) const;
  /// The same test for one sphere, for callers that fold it into their own loop over spheres;
  /// `valid()` says whether the list was built for this many spheres at all.
  bool moved_too_far(std::size_t i, const Vec3& position) const {
    return (position - reference_[i]).squaredNorm() > 0.25 * skin_ * skin_;
  }
  bool valid(std::size_t sphere_count) const { return reference_.size() == sphere_count && sphere_count > 0; }

  /// Renumbers spheres (old index i becomes old_to_new[i], a permutation), keeping every listed
  /// pair and its history; rows are re-sorted so the list stays a valid half list.
  void permute(const std::vector<std::uint32_t>& old_to_new);

  /// Remaps indices after spheres were removed (old-to-new, -1 removed); keeps the histories.
  void remap(const std::vector<long>& old_to_new);

  /// Rows [first, last) of part `part` of `parts` for a parallel pass over the list: contiguous
  /// (neighbours stay near in memory) and of equal estimated work, counted at the build as
  /// 1 per row, 6 more per non-empty row, 4 per listed pair and 24 more per pair then in contact,
  /// in proportion to the instructions the pair loop spends on each (callgrind, least squares over
  /// two splits of the N = 50,000 bed under rain: ~9, ~61, ~42 and ~250; the former weights 1 per
  /// row, 1 per pair apart, 13 per pair in contact gave one thread 1.7x the other's work). A bed
  /// under sparse rain split into halves by index gave one thread the bed. Depends only on the
  /// list and its build positions, so a restart splits the same way.
  std::pair<std::size_t, std::size_t> rows_for(int part, int parts) const;
  /// Recounts the work per row from the build positions (after load(), which has no radii).
  void weigh_rows(const std::vector<double>& radius, int threads = 1);

  const std::vector<std::uint32_t>& offsets() const { return offsets_; }
  const std::vector<std::uint32_t>& neighbours() const { return neighbours_; }
  std::vector<contact::ContactHistory>& history() { return history_; }
  /// Per listed pair: 1 while its history may be non-zero (the pair touched since it was last
  /// cleared). A pair apart with 0 needs no look at its 48-byte history, which most listed pairs
  /// are; the contact loop keeps it up to date.
  std::vector<std::uint8_t>& touching() { return touching_; }
  const std::vector<contact::ContactHistory>& history() const { return history_; }
  std::size_t builds() const { return builds_; }
  void invalidate() { reference_.clear(); }

  void save(ByteWriter& out) const {
    out.put_vector(offsets_);
    out.put_vector(neighbours_);
    out.put_vector(history_);
    out.put_vector(reference_);
    out.put(skin_);
    out.put(builds_);
  }
  void load(ByteReader& in) {
    offsets_ = in.get_vector<std::uint32_t>();
    neighbours_ = in.get_vector<std::uint32_t>();
    history_ = in.get_vector<contact::ContactHistory>();
    touching_from_history();
    reference_ = in.get_vector<Vec3>();
    skin_ = in.get<double>();
    builds_ = in.get<std::size_t>();
  }

 private:
  void touching_from_history();
  std::vector<std::uint32_t> offsets_{0};   // row i is neighbours_[offsets_[i] .. offsets_[i+1])
  std::vector<std::uint32_t> neighbours_;   // j > i, ascending within a row
  std::vector<contact::ContactHistory> history_;
  std::vector<std::uint8_t> touching_;      // see touching(); not saved: a non-zero history implies it
  std::vector<Vec3> reference_;             // positions at the last build
  std::vector<std::uint64_t> work_prefix_{0};  // see rows_for(): work of rows [0, i)
  double skin_ = 0.0;
  std::size_t builds_ = 0;
};

}  // namespace calbench::dem::neighbour
