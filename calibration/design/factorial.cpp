#include "calibration/design/factorial.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <sstream>
#include <stdexcept>

namespace calbench::calibration {

namespace {
constexpr std::string_view letters = "ABCDEFGHJKLMNOPQRSTUVWXYZ";

int letter_index(char c) {
  const auto pos = letters.find(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
  return pos == std::string_view::npos ? -1 : static_cast<int>(pos);
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}
}  // namespace

char factor_letter(int index) {
  if (index < 0 || index >= static_cast<int>(letters.size()))
    throw std::invalid_argument("factor " + std::to_string(index + 1) + ": only " +
                                std::to_string(letters.size()) + " factors can be named by letters");
  return letters[static_cast<std::size_t>(index)];
}

std::string roman(int value) {
  static const char* const numerals[] = {"0", "I", "II", "III", "IV", "V", "VI", "VII", "VIII", "IX", "X"};
  if (value >= 0 && value <= 10) return numerals[value];
  return std::to_string(value);
}

std::string word_name(unsigned word, bool negative) {
  std::string name = negative ? "-" : "";
  for (int i = 0; i < 32; ++i)
    if (word & (1u << i)) name += factor_letter(i);
  return name;
}

Design full_factorial(const std::vector<Factor>& factors, const std::vector<int>& levels_in, int center_points) {
  const int k = static_cast<int>(factors.size());
  if (k < 1) throw std::invalid_argument("full factorial: no factors given");
  std::vector<int> levels = levels_in;
  if (levels.size() == 1) levels.assign(static_cast<std::size_t>(k), levels_in[0]);
  if (static_cast<int>(levels.size()) != k)
    throw std::invalid_argument("full factorial: " + std::to_string(levels.size()) + " level counts given for " +
                                std::to_string(k) + " factors; give one, or one per factor");
  long long runs = 1;
  for (int j = 0; j < k; ++j) {
    if (levels[j] < 2)
      throw std::invalid_argument("full factorial: factor " + factors[j].name + " has " + std::to_string(levels[j]) +
                                  " levels; expected 2 or more");
    runs *= levels[j];
    if (runs > 1'000'000) throw std::invalid_argument("full factorial: more than 1,000,000 runs");
  }
  Design d;
  d.kind = "factorial";
  d.factors = factors;
  d.coded.resize(runs, k);
  for (long long r = 0; r < runs; ++r) {
    long long rest = r;
    for (int j = 0; j < k; ++j) {
      const int level = static_cast<int>(rest % levels[j]);
      rest /= levels[j];
      d.coded(r, j) = -1.0 + 2.0 * level / (levels[j] - 1);
    }
  }
  d.point_types.assign(static_cast<std::size_t>(runs), PointType::factorial);
  reset_order(d);
  add_center_points(d, center_points);
  std::ostringstream s;
  s << "factorial k=" << k << " levels=";
  for (int j = 0; j < k; ++j) s << (j ? "x" : "") << levels[j];
  s << " center=" << center_points << " runs=" << d.runs();
  d.summary = s.str();
  return d;
}

std::vector<FractionalGenerator> parse_generators(const std::string& spec, int k) {
  std::string text = spec;
  std::replace(text.begin(), text.end(), ';', ',');
  std::vector<FractionalGenerator> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::stringstream words(item);
    std::string one;
    while (words >> one) {
      const auto eq = one.find('=');
      if (eq != 1 || one.size() < 3)
        throw std::invalid_argument("generator '" + one + "': expected LETTER=WORD, e.g. D=ABC");
      FractionalGenerator g;
      g.generated = letter_index(one[0]);
      if (g.generated < 0 || g.generated >= k)
        throw std::invalid_argument("generator '" + one + "': '" + one.substr(0, 1) + "' is not one of the " +
                                    std::to_string(k) + " factors A.." + factor_letter(k - 1));
      std::string word = trim(one.substr(2));
      if (!word.empty() && (word[0] == '-' || word[0] == '+')) {
        g.negative = word[0] == '-';
        word = word.substr(1);
      }
      if (word.empty()) throw std::invalid_argument("generator '" + one + "': the word after '=' is empty");
      for (char c : word) {
        const int f = letter_index(c);
        if (f < 0 || f >= k)
          throw std::invalid_argument("generator '" + one + "': '" + std::string(1, c) + "' is not one of the " +
                                      std::to_string(k) + " factors A.." + factor_letter(k - 1));
        if (g.base_word & (1u << f))
          throw std::invalid_argument("generator '" + one + "': letter '" + std::string(1, c) + "' repeated");
        g.base_word |= 1u << f;
      }
      out.push_back(g);
    }
  }
  unsigned generated_set = 0;
  for (const auto& g : out) {
    if (generated_set & (1u << g.generated))
      throw std::invalid_argument(std::string("generators: factor ") + factor_letter(g.generated) +
                                  " is generated twice");
    generated_set |= 1u << g.generated;
  }
  for (const auto& g : out)
    if (g.base_word & generated_set)
      throw std::invalid_argument("generator '" + std::string(1, factor_letter(g.generated)) + "=" +
                                  word_name(g.base_word, false) +
                                  "': its word must use base factors only, not generated ones (" +
                                  word_name(g.base_word & generated_set, false) + ")");
  if (static_cast<int>(out.size()) >= k)
    throw std::invalid_argument("generators: " + std::to_string(out.size()) + " generators for " +
                                std::to_string(k) + " factors leave no base factor");
  return out;
}

Eigen::MatrixXd two_level_core(int k, const std::vector<FractionalGenerator>& generators) {
  std::vector<bool> generated(static_cast<std::size_t>(k), false);
  for (const auto& g : generators) generated[static_cast<std::size_t>(g.generated)] = true;
  std::vector<int> base;
  for (int j = 0; j < k; ++j)
    if (!generated[static_cast<std::size_t>(j)]) base.push_back(j);
  const Eigen::Index runs = Eigen::Index{1} << base.size();
  Eigen::MatrixXd x(runs, k);
  for (Eigen::Index r = 0; r < runs; ++r) {
    for (std::size_t b = 0; b < base.size(); ++b) x(r, base[b]) = ((r >> b) & 1) ? 1.0 : -1.0;
    for (const auto& g : generators) {
      double v = g.negative ? -1.0 : 1.0;
      for (int j = 0; j < k; ++j)
        if (g.base_word & (1u << j)) v *= x(r, j);
      x(r, g.generated) = v;
    }
  }
  return x;
}

DefiningRelation defining_relation(const std::vector<FractionalGenerator>& generators) {
  DefiningRelation rel;
  const std::size_t p = generators.size();
  for (unsigned subset = 1; subset < (1u << p); ++subset) {
    unsigned word = 0;
    bool negative = false;
    for (std::size_t i = 0; i < p; ++i)
      if (subset & (1u << i)) {
        word ^= generators[i].base_word | (1u << generators[i].generated);
        negative ^= generators[i].negative;
      }
    rel.words.emplace_back(word, negative);
  }
  std::stable_sort(rel.words.begin(), rel.words.end(), [](const auto& a, const auto& b) {
    const int la = std::popcount(a.first), lb = std::popcount(b.first);
    return la != lb ? la < lb : a.first < b.first;
  });
  if (!rel.words.empty()) rel.resolution = std::popcount(rel.words.front().first);
  return rel;
}

Design fractional_factorial(const std::vector<Factor>& factors, const std::string& spec, int center_points) {
  const int k = static_cast<int>(factors.size());
  if (k < 2) throw std::invalid_argument("fractional factorial: needs at least 2 factors");
  if (k > 24) throw std::invalid_argument("fractional factorial: at most 24 factors");
  const auto generators = parse_generators(spec, k);
  if (generators.empty())
    throw std::invalid_argument("fractional factorial: no generators given; expected e.g. --generators \"D=ABC\"");
  Design d;
  d.kind = "fractional";
  d.factors = factors;
  d.coded = two_level_core(k, generators);
  d.point_types.assign(static_cast<std::size_t>(d.coded.rows()), PointType::factorial);
  reset_order(d);
  const auto rel = defining_relation(generators);
  d.resolution = rel.resolution;
  for (const auto& [word, negative] : rel.words) d.defining_relation.push_back("I = " + word_name(word, negative));
  add_center_points(d, center_points);
  std::ostringstream s;
  s << "fractional k=" << k << " p=" << generators.size() << " resolution=" << roman(rel.resolution)
    << " generators=";
  for (std::size_t i = 0; i < generators.size(); ++i)
    s << (i ? "," : "") << factor_letter(generators[i].generated) << '='
      << word_name(generators[i].base_word, generators[i].negative);
  s << " center=" << center_points << " runs=" << d.runs();
  d.summary = s.str();
  return d;
}

}  // namespace calbench::calibration
