#include <catch2/catch.hpp>

#include <gsl/gsl_qrng.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <set>

#include "calibration/design/box_behnken.hpp"
#include "calibration/design/central_composite.hpp"
#include "calibration/design/factorial.hpp"
#include "calibration/design/plackett_burman.hpp"
#include "calibration/design/space_filling.hpp"

using namespace calbench::calibration;

namespace {
std::vector<Factor> unit_factors(int k) {
  std::vector<Factor> f;
  for (int i = 0; i < k; ++i) f.push_back({"X" + std::to_string(i + 1), -1, 1});
  return f;
}

std::vector<Factor> paper_factors() { return parse_factors("X1=0.16:0.48,X2=0.45:0.65,X3=0.10:0.20"); }

long count(const Design& d, PointType t) { return std::count(d.point_types.begin(), d.point_types.end(), t); }

// Largest |x_i . x_j| / N over distinct columns.
double max_column_cross_product(const Eigen::MatrixXd& x) {
  const Eigen::MatrixXd g = x.transpose() * x;
  double worst = 0;
  for (Eigen::Index i = 0; i < g.rows(); ++i)
    for (Eigen::Index j = 0; j < g.cols(); ++j)
      if (i != j) worst = std::max(worst, std::abs(g(i, j)));
  return worst;
}

bool is_permutation_of_1_to_n(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] != static_cast<int>(i) + 1) return false;
  return true;
}
}  // namespace

TEST_CASE("a rotatable central composite design for three factors and six centre points has 20 runs", "[unit]") {
  const Design d = central_composite(paper_factors(), {AlphaRule::parse("rotatable"), 6, ""});
  CHECK(d.runs() == 20);
  CHECK(count(d, PointType::factorial) == 8);
  CHECK(count(d, PointType::axial) == 6);
  CHECK(count(d, PointType::center) == 6);
  CHECK(d.alpha == Approx(1.68179).margin(5e-6));
  CHECK(d.alpha == Approx(std::pow(8.0, 0.25)).epsilon(1e-14));
  // Standard order as in the paper's Table 3: Yates order, then -a/+a per axis, then centres.
  CHECK(d.coded.row(0) == Eigen::RowVector3d(-1, -1, -1));
  CHECK(d.coded.row(1) == Eigen::RowVector3d(1, -1, -1));
  CHECK(d.coded.row(4) == Eigen::RowVector3d(-1, -1, 1));
  CHECK(d.coded.row(8) == Eigen::RowVector3d(-d.alpha, 0, 0));
  CHECK(d.coded.row(13) == Eigen::RowVector3d(0, 0, d.alpha));
  CHECK(d.coded.row(19) == Eigen::RowVector3d(0, 0, 0));
  // Actual values of the axial points are Table 2's outer levels (0.05 and 0.59 for X1).
  const Eigen::MatrixXd a = d.actual();
  CHECK(a(8, 0) == Approx(0.32 - 1.68179 * 0.16).margin(1e-5));
  CHECK(a(9, 0) == Approx(0.59).margin(0.005));
  CHECK(a(0, 0) == Approx(0.16));
  CHECK(a(1, 1) == Approx(0.45));
  CHECK(a(19, 2) == Approx(0.15));
}

TEST_CASE("the rotatable central composite design satisfies the fourth-moment condition of rotatability", "[unit]") {
  for (int k = 2; k <= 6; ++k) {
    const Design d = central_composite(unit_factors(k), {AlphaRule::parse("rotatable"), 3, ""});
    const Eigen::ArrayXXd x = d.coded.array();
    const double n = static_cast<double>(d.runs());
    for (int i = 0; i < k; ++i) {
      const double pure = x.col(i).pow(4).sum() / n;
      for (int j = 0; j < k; ++j) {
        if (i == j) continue;
        const double mixed = (x.col(i).square() * x.col(j).square()).sum() / n;
        CHECK(pure == Approx(3 * mixed).epsilon(1e-12));
        // Odd moments vanish (x_i^3 x_j, x_i x_j, x_i^2 x_j): the design is symmetric.
        CHECK(std::abs((x.col(i).cube() * x.col(j)).sum()) < 1e-12);
        CHECK(std::abs((x.col(i) * x.col(j)).sum()) < 1e-12);
      }
    }
  }
  // A face-centred design is not rotatable: the check above would fail for it.
  const Design face = central_composite(unit_factors(3), {AlphaRule::parse("face"), 3, ""});
  const Eigen::ArrayXXd x = face.coded.array();
  CHECK(x.col(0).pow(4).sum() != Approx(3 * (x.col(0).square() * x.col(1).square()).sum()));
}

TEST_CASE("each alpha rule gives its formula's value", "[unit]") {
  CHECK(ccd_alpha(AlphaRule::parse("face"), 3, 8, 6) == 1.0);
  CHECK(ccd_alpha(AlphaRule::parse("spherical"), 3, 8, 6) == Approx(std::sqrt(3.0)));
  CHECK(ccd_alpha(AlphaRule::parse("practical"), 3, 8, 6) == Approx(std::pow(3.0, 0.25)));
  CHECK(ccd_alpha(AlphaRule::parse("practical"), 6, 64, 6) == Approx(1.56508).margin(1e-5));
  CHECK(ccd_alpha(AlphaRule::parse("1.5"), 3, 8, 6) == 1.5);
  CHECK(ccd_alpha(AlphaRule::parse("rotatable"), 5, 16, 6) == Approx(2.0));
  // Orthogonal: k = 2, F = 4, n0 = 1 gives the textbook alpha = 1 (N = 9, the 3^2 factorial).
  CHECK(ccd_alpha(AlphaRule::parse("orthogonal"), 2, 4, 1) == Approx(1.0));
  CHECK(ccd_alpha(AlphaRule::parse("orthogonal"), 3, 8, 6) == Approx(std::sqrt((std::sqrt(160.0) - 8) / 2)));
  CHECK_THROWS_WITH(AlphaRule::parse("wide"), Catch::Contains("'wide'") && Catch::Contains("rotatable"));
  CHECK_THROWS_AS(AlphaRule::parse("-1"), std::invalid_argument);
}

TEST_CASE("the orthogonal alpha makes the centred quadratic columns orthogonal", "[unit]") {
  for (int centres : {1, 4, 6, 10}) {
    for (int k : {2, 3, 4}) {
      const Design d = central_composite(unit_factors(k), {AlphaRule::parse("orthogonal"), centres, ""});
      Eigen::MatrixXd q = d.coded.array().square().matrix();
      q.rowwise() -= q.colwise().mean();
      CHECK(max_column_cross_product(q) < 1e-10);
      // With another alpha the quadratic columns are correlated, so this check can fail (the
      // rotatable alpha is never the orthogonal one for these sizes).
      const Design r = central_composite(unit_factors(k), {AlphaRule::parse("rotatable"), centres, ""});
      REQUIRE(std::abs(r.alpha - d.alpha) > 0.01);
      Eigen::MatrixXd qr = r.coded.array().square().matrix();
      qr.rowwise() -= qr.colwise().mean();
      CHECK(max_column_cross_product(qr) > 1e-3);
    }
  }
}

TEST_CASE("a central composite design can sit on a half-fraction core", "[unit]") {
  const Design d = central_composite(unit_factors(5), {AlphaRule::parse("rotatable"), 6, "E=ABCD"});
  CHECK(d.runs() == 16 + 10 + 6);
  CHECK(d.alpha == Approx(2.0));
  CHECK(d.resolution == 5);
}

TEST_CASE("a Box-Behnken design has the published run counts and orthogonal main effects", "[unit]") {
  const std::vector<std::pair<int, int>> runs{{3, 12}, {4, 24}, {5, 40}, {6, 48}, {7, 56}};
  for (const auto& [k, n] : runs) {
    const Design d = box_behnken(unit_factors(k), 3);
    CHECK(d.runs() == n + 3);
    CHECK(count(d, PointType::edge) == n);
    CHECK(max_column_cross_product(d.coded) < 1e-12);
    for (int j = 0; j < k; ++j) {
      CHECK(std::abs(d.coded.col(j).sum()) < 1e-12);
      std::set<double> levels(d.coded.col(j).data(), d.coded.col(j).data() + d.runs());
      CHECK(levels == std::set<double>{-1, 0, 1});
    }
    // No corner points: every non-centre run has between 2 and 3 non-zero coordinates.
    for (Eigen::Index r = 0; r < n; ++r) {
      const auto nonzero = (d.coded.row(r).array() != 0).count();
      CHECK(nonzero >= 2);
      CHECK(nonzero <= 3);
    }
  }
  // The paper-sized design: 12 edge runs + 5 centres = 17.
  CHECK(box_behnken(paper_factors(), 5).runs() == 17);
  CHECK_THROWS_WITH(box_behnken(unit_factors(8), 3), Catch::Contains("8 factors"));
  CHECK_THROWS_AS(box_behnken(unit_factors(2), 3), std::invalid_argument);
}

TEST_CASE("a Box-Behnken design for six factors supports the full quadratic model", "[unit]") {
  const Design d = box_behnken(unit_factors(6), 6);
  // Every two-factor interaction must be estimable: the model matrix has full column rank.
  Eigen::MatrixXd m(d.runs(), 28);
  int c = 0;
  m.col(c++).setOnes();
  for (int i = 0; i < 6; ++i) m.col(c++) = d.coded.col(i);
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) m.col(c++) = d.coded.col(i).cwiseProduct(d.coded.col(j));
  for (int i = 0; i < 6; ++i) m.col(c++) = d.coded.col(i).cwiseAbs2();
  CHECK(Eigen::FullPivLU<Eigen::MatrixXd>(m).rank() == 28);
}

TEST_CASE("a full factorial crosses every level of every factor", "[unit]") {
  const Design d = full_factorial(paper_factors(), {3, 2, 4});
  CHECK(d.runs() == 24);
  CHECK(d.coded.row(0) == Eigen::RowVector3d(-1, -1, -1));
  CHECK(d.coded.row(1) == Eigen::RowVector3d(0, -1, -1));
  CHECK(d.coded(23, 2) == 1.0);
  CHECK(d.coded(1, 2) == -1.0);
  std::set<std::vector<double>> distinct;
  for (Eigen::Index r = 0; r < d.runs(); ++r) distinct.insert({d.coded(r, 0), d.coded(r, 1), d.coded(r, 2)});
  CHECK(distinct.size() == 24);
  const Design two = full_factorial(unit_factors(4), {2}, 2);
  CHECK(two.runs() == 18);
  CHECK(max_column_cross_product(two.coded) < 1e-12);
  CHECK_THROWS_WITH(full_factorial(paper_factors(), {3, 1, 2}), Catch::Contains("X2") && Catch::Contains("1 levels"));
}

TEST_CASE("a fractional factorial from generators reports its resolution and defining relation", "[unit]") {
  const Design half = fractional_factorial(unit_factors(4), "D=ABC");
  CHECK(half.runs() == 8);
  CHECK(half.resolution == 4);
  REQUIRE(half.defining_relation.size() == 1);
  CHECK(half.defining_relation[0] == "I = ABCD");
  for (Eigen::Index r = 0; r < 8; ++r)
    CHECK(half.coded(r, 3) == half.coded(r, 0) * half.coded(r, 1) * half.coded(r, 2));
  CHECK(max_column_cross_product(half.coded) < 1e-12);

  const Design quarter = fractional_factorial(unit_factors(5), "D=AB,E=AC");
  CHECK(quarter.runs() == 8);
  CHECK(quarter.resolution == 3);
  CHECK(quarter.defining_relation.size() == 3);  // ABD, ACE, BCDE

  const Design res5 = fractional_factorial(unit_factors(5), "E=ABCD");
  CHECK(res5.resolution == 5);
  const Design res4 = fractional_factorial(unit_factors(6), "E=ABC,F=BCD");
  CHECK(res4.resolution == 4);
  CHECK(res4.runs() == 16);
  const Design negative = fractional_factorial(unit_factors(4), "D=-ABC");
  CHECK(negative.defining_relation[0] == "I = -ABCD");
  CHECK(negative.coded(0, 3) == -negative.coded(0, 0) * negative.coded(0, 1) * negative.coded(0, 2));

  CHECK_THROWS_WITH(fractional_factorial(unit_factors(4), "D=ABX"), Catch::Contains("'X'"));
  CHECK_THROWS_WITH(fractional_factorial(unit_factors(5), "D=AB,E=AD"), Catch::Contains("base factors only"));
  CHECK_THROWS_WITH(fractional_factorial(unit_factors(4), "ABC"), Catch::Contains("LETTER=WORD"));
}

TEST_CASE("Plackett-Burman designs have orthogonal balanced columns for every published size", "[unit]") {
  for (int n : plackett_burman_sizes()) {
    const Design d = plackett_burman(unit_factors(n - 1), n);
    CHECK(d.runs() == n);
    // X^T X = N I: every pair of the N - 1 columns is orthogonal, every column balanced.
    const Eigen::MatrixXd g = d.coded.transpose() * d.coded;
    CHECK((g - n * Eigen::MatrixXd::Identity(n - 1, n - 1)).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(d.coded.colwise().sum().cwiseAbs().maxCoeff() < 1e-12);
  }
  CHECK(plackett_burman(unit_factors(11)).runs() == 12);
  CHECK(plackett_burman(unit_factors(7)).runs() == 8);
  CHECK(plackett_burman(unit_factors(8)).runs() == 12);
  const Design fold = plackett_burman(unit_factors(5), 12, true);
  CHECK(fold.runs() == 24);
  CHECK((fold.coded.topRows(12) + fold.coded.bottomRows(12)).cwiseAbs().maxCoeff() == 0.0);
  CHECK_THROWS_WITH(plackett_burman(unit_factors(3), 10), Catch::Contains("runs 10"));
  CHECK_THROWS_WITH(plackett_burman(unit_factors(9), 8), Catch::Contains("9 factors"));
}

TEST_CASE("a Latin hypercube puts exactly one point in each stratum of each factor", "[unit]") {
  const int n = 17;
  const Design d = latin_hypercube(paper_factors(), {n, 42, 1});
  REQUIRE(d.runs() == n);
  const Eigen::MatrixXd u = unit_cube(d);
  for (int j = 0; j < 3; ++j) {
    std::vector<int> hits(n, 0);
    for (int i = 0; i < n; ++i) {
      REQUIRE(u(i, j) >= 0.0);
      REQUIRE(u(i, j) < 1.0);
      ++hits[static_cast<std::size_t>(std::floor(u(i, j) * n))];
    }
    CHECK(std::all_of(hits.begin(), hits.end(), [](int h) { return h == 1; }));
  }
  // Actual values fill the factor range, not the factorial core only.
  const Eigen::MatrixXd a = d.actual();
  CHECK(a.col(0).minCoeff() >= 0.16);
  CHECK(a.col(0).maxCoeff() <= 0.48);
  CHECK(a.col(0).minCoeff() < 0.16 + 0.32 / n);
}

TEST_CASE("a Latin hypercube is fixed by its seed and maximin restarts spread it out", "[unit]") {
  const Design a = latin_hypercube(paper_factors(), {20, 7, 1});
  const Design b = latin_hypercube(paper_factors(), {20, 7, 1});
  const Design c = latin_hypercube(paper_factors(), {20, 8, 1});
  CHECK(a.coded == b.coded);
  CHECK(a.coded != c.coded);
  // The maximin design keeps the best of 50 candidates, the first of which is design `a`.
  const Design m = latin_hypercube(paper_factors(), {20, 7, 50});
  CHECK(min_pairwise_distance(unit_cube(m)) >= min_pairwise_distance(unit_cube(a)));
  CHECK(min_pairwise_distance(unit_cube(m)) > 0.1);
}

TEST_CASE("Sobol points are GSL's sequence, starting 0.5, 0.75, 0.25", "[unit]") {
  const Design d = sobol(paper_factors(), 64);
  const Eigen::MatrixXd u = unit_cube(d);
  CHECK(u(0, 0) == Approx(0.5));
  CHECK(u(1, 0) == Approx(0.75));
  CHECK(u(2, 0) == Approx(0.25));
  CHECK(u(1, 1) == Approx(0.25));
  gsl_qrng* q = gsl_qrng_alloc(gsl_qrng_sobol, 3);
  double p[3];
  for (int i = 0; i < 64; ++i) {
    gsl_qrng_get(q, p);
    for (int j = 0; j < 3; ++j) CHECK(u(i, j) == Approx(p[j]).margin(1e-15));
  }
  gsl_qrng_free(q);
  // The first 2^m points of a Sobol sequence hit each of 2^m strata of every dimension once. GSL
  // leaves out the sequence's first point (the origin), so its first 63 points and the origin do.
  for (int j = 0; j < 3; ++j) {
    std::set<int> strata{0};
    for (int i = 0; i < 63; ++i) strata.insert(static_cast<int>(std::floor(u(i, j) * 64)));
    CHECK(strata.size() == 64);
  }
  const Design skipped = sobol(paper_factors(), 4, 2);
  CHECK(unit_cube(skipped)(0, 0) == Approx(0.25));
  CHECK_THROWS_AS(sobol(unit_factors(41), 8), std::invalid_argument);
}

TEST_CASE("the run order is a permutation fixed by the seed and changed by another seed", "[unit]") {
  Design a = central_composite(paper_factors(), {AlphaRule::parse("rotatable"), 6, ""});
  Design b = a;
  Design c = a;
  CHECK(a.run_order == a.std_order);
  randomize_run_order(a, 2026);
  randomize_run_order(b, 2026);
  randomize_run_order(c, 2027);
  CHECK(is_permutation_of_1_to_n(a.run_order));
  CHECK(a.run_order == b.run_order);
  CHECK(a.run_order != c.run_order);
  CHECK(a.run_order != a.std_order);
}

TEST_CASE("the run order of the paper's CCD at seed 2026 is the pinned one on every platform", "[regression]") {
  Design a = central_composite(paper_factors(), {AlphaRule::parse("rotatable"), 6, ""});
  randomize_run_order(a, 2026);
  // The order this shuffle gave when it was written. std::mt19937_64's sequence is fixed by the
  // standard and the shuffle uses raw words only, so a change here means a changed algorithm
  // (design files written before would not match).
  const std::vector<int> pinned{14, 17, 12, 6, 18, 13, 9, 10, 11, 8, 5, 1, 15, 19, 7, 3, 20, 4, 16, 2};
  CHECK(a.run_order == pinned);
}

TEST_CASE("SeededRandom draws integers below a bound without bias", "[statistics]") {
  // 60,000 draws in [0, 6): each count is binomial(60000, 1/6), sd = 91.3; allow 4.5 sd.
  SeededRandom r(1);
  std::vector<int> hits(6, 0);
  for (int i = 0; i < 60000; ++i) ++hits[r.below(6)];
  for (int h : hits) CHECK(std::abs(h - 10000) < 411);
  double sum = 0;
  for (int i = 0; i < 60000; ++i) sum += r.uniform();
  // Mean of 60,000 uniforms: sd = sqrt(1/12/60000) = 0.00118; allow 4.5 sd.
  CHECK(std::abs(sum / 60000 - 0.5) < 0.0053);
}

TEST_CASE("coding maps the range ends to exactly -1 and +1 and back", "[unit]") {
  for (const auto& f : parse_factors("X1=0.16:0.48,X2=0.45:0.65,X3=0.10:0.20,T=-3.7:12.1")) {
    CHECK(f.to_coded(f.low) == -1.0);
    CHECK(f.to_coded(f.high) == 1.0);
    CHECK(f.to_actual(-1.0) == f.low);
    CHECK(f.to_actual(1.0) == f.high);
    CHECK(f.to_coded(f.center()) == Approx(0.0).margin(1e-15));
    CHECK(f.to_actual(f.to_coded(0.3)) == Approx(0.3).epsilon(1e-14));
  }
}

TEST_CASE("every factor of a Box-Behnken design is varied equally often, and k = 7 pairs each once", "[unit]") {
  // The published designs come from balanced (k = 3..5, 7) and partially balanced (k = 6) incomplete
  // block designs: each factor is in the same number of blocks, so sum x_i^2 is the same for all i.
  // (A block list with {1,5,6} for k = 6 instead of {2,5,6} would fail here: factor 1 in four
  // blocks, factor 2 in two.)
  for (int k = 3; k <= 7; ++k) {
    const Design d = box_behnken(unit_factors(k), 0);
    const Eigen::VectorXd second = d.coded.array().square().colwise().sum().transpose();
    CHECK(second.maxCoeff() == second.minCoeff());
  }
  const Design seven = box_behnken(unit_factors(7), 0);
  const Eigen::ArrayXXd x = seven.coded.array();
  for (int i = 0; i < 7; ++i)
    for (int j = i + 1; j < 7; ++j) CHECK((x.col(i).square() * x.col(j).square()).sum() == 8.0);
}
