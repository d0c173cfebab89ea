// `calbench particle build`: one stalk particle from a template (data/particles/*.toml), written
// as VTK for ParaView, with its sphere counts, union volume, mass, inertia and shape error.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "bench/cli/command.hpp"
#include "bench/io/vtk_spheres.hpp"
#include "bench/particle/stalk_template.hpp"
#include "dem/particle/stalk.hpp"

namespace calbench::cli {
namespace {

struct Options {
  std::string level = "paper";
  std::string template_path = particle::default_stalk_template;
  std::string out;
  double scale = 0.0, diameter_scale = 0.0, length_scale = 0.0;
  long long seed = -1;
  bool json = false;
};

void check_factor(const char* option, double value) {
  if (value != 0.0 && !(value > 0.0 && value <= 100.0)) {
    std::ostringstream s;
    s << option << " = " << value << ": expected a size factor in (0, 100]";
    throw InputError(s.str());
  }
}

void build(const Options& o) {
  check_factor("--scale", o.scale);
  check_factor("--diameter-scale", o.diameter_scale);
  check_factor("--length-scale", o.length_scale);
  const auto stalk = particle::load_stalk_template(o.template_path);
  const auto& level = stalk.level(o.level);

  dem::particle::SizeFactors size{1.0, 1.0};
  std::string size_source = "basic particle";
  if (o.seed >= 0) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(o.seed));
    size = dem::particle::draw_size(stalk.size_law, rng);
    size_source = "drawn from the template's size law, seed " + std::to_string(o.seed);
  }
  if (o.scale > 0.0) size = {o.scale, o.scale}, size_source = "--scale";
  if (o.diameter_scale > 0.0) size.diameter = o.diameter_scale, size_source = "given";
  if (o.length_scale > 0.0) size.length = o.length_scale, size_source = "given";

  const auto p = dem::particle::build_stalk(stalk, level, size.diameter, size.length);
  const auto error = dem::particle::shape_error(p);
  const auto epidermis = p.count(dem::particle::Tissue::epidermis), inner = p.count(dem::particle::Tissue::inner);
  const double cylinder_volume = M_PI * 0.25 * p.diameter * p.diameter * p.length;
  const bool has_shell = epidermis > 0;
  const double gap = has_shell ? dem::particle::epidermis_gap(p) : 0.0;

  std::vector<double> tissue(p.tissue.size());
  for (std::size_t i = 0; i < tissue.size(); ++i) tissue[i] = static_cast<int>(p.tissue[i]);
  write_file_atomically(o.out, io::spheres_vtk(p.shape.centres, p.shape.radii, {{"tissue", tissue}},
                                               "calbench particle " + stalk.name + " level " + level.name +
                                                   " (tissue 0 = epidermis, 1 = inner)"));

  const auto& I = p.mass.principal_moments;
  if (o.json) {
    nlohmann::json j{
        {"template", stalk.name},
        {"template_source", o.template_path},
        {"level", level.name},
        {"kind", level.kind},
        {"scale", size.diameter == size.length ? nlohmann::json(size.diameter) : nlohmann::json(nullptr)},
        {"diameter_factor", size.diameter},
        {"length_factor", size.length},
        {"size_source", size_source},
        {"length_m", p.length},
        {"diameter_m", p.diameter},
        {"spheres", {{"epidermis", epidermis}, {"inner", inner}, {"total", p.shape.radii.size()}}},
        {"volume_m3", p.mass.volume},
        {"cylinder_volume_m3", cylinder_volume},
        {"density_kg_m3", stalk.density},
        {"mass_kg", p.mass.mass},
        {"centre_of_mass_m", {p.mass.centre.x(), p.mass.centre.y(), p.mass.centre.z()}},
        {"principal_inertia_kg_m2", {I[0], I[1], I[2]}},
        {"shape_error",
         {{"volume_relative", error.volume_relative},
          {"axial_inertia_relative", error.axial_inertia_relative},
          {"transverse_inertia_relative", error.transverse_inertia_relative},
          {"outline_protrusion_max_m", error.outline_protrusion_max},
          {"outline_indent_max_m", error.outline_indent_max},
          {"outline_rms_m", error.outline_rms}}},
        {"epidermis_gap_m", has_shell ? nlohmann::json(gap) : nlohmann::json(nullptr)},
        {"provenance", stalk.provenance},
        {"out", o.out}};
    std::cout << j.dump(2) << '\n';
    return;
  }
  std::cout << std::setprecision(4);
  std::cout << stalk.name << ", level " << level.name << " (" << level.kind << "), diameter x " << size.diameter
            << ", length x " << size.length << " (" << size_source << ")\n"
            << "  spheres: " << epidermis << " epidermis + " << inner << " inner = " << p.shape.radii.size() << '\n'
            << "  cylinder " << p.length * 1e3 << " mm x " << p.diameter * 1e3 << " mm\n"
            << "  union volume " << p.mass.volume << " m^3 (" << 100.0 * error.volume_relative
            << " % against the cylinder), mass " << p.mass.mass << " kg at " << stalk.density << " kg/m^3\n"
            << "  principal inertia " << I[0] << ", " << I[1] << ", " << I[2] << " kg m^2 (axial "
            << 100.0 * error.axial_inertia_relative << " %, transverse " << 100.0 * error.transverse_inertia_relative
            << " % against the solid cylinder of the same mass)\n"
            << "  outline: protrusion max " << error.outline_protrusion_max * 1e3 << " mm, indent max "
            << error.outline_indent_max * 1e3 << " mm, RMS " << error.outline_rms * 1e3 << " mm\n";
  if (has_shell)
    std::cout << "  epidermis shell " << (gap < 0.0 ? "closed" : "OPEN") << " (largest mid-surface gap " << gap * 1e3
              << " mm; negative = covered)\n";
  if (!stalk.provenance.empty()) std::cout << "  note: " << stalk.provenance << '\n';
  std::cout << "  wrote " << o.out << '\n';
}

void add(CLI::App& root) {
  auto& particle = group(root, "particle", "Particle templates (the stalk clump) for ParaView and inspection");
  auto* cmd = particle.add_subcommand("build", "Build one particle from a template and write it as VTK");
  static Options o;
  cmd->add_option("--level", o.level, "Resolution level of the template (e.g. paper, medium, coarse)")
      ->capture_default_str();
  cmd->add_option("--template", o.template_path, "Template file (TOML), or an embedded path")->capture_default_str();
  cmd->add_option("--out", o.out, "VTK file to write (legacy PolyData, one vertex per sphere)")->required();
  auto* scale = cmd->add_option("--scale", o.scale, "Size factor of diameter and length together");
  auto* diameter = cmd->add_option("--diameter-scale", o.diameter_scale, "Size factor of the diameter alone");
  auto* length = cmd->add_option("--length-scale", o.length_scale, "Size factor of the length alone");
  auto* seed = cmd->add_option("--seed", o.seed, "Draw the size factors from the template's size law with this seed");
  scale->excludes(diameter)->excludes(length)->excludes(seed);
  seed->excludes(diameter)->excludes(length);
  cmd->add_flag("--json", o.json, "Print the result as JSON");
  cmd->callback([] { build(o); });
}

const CommandRegistration registration{65, add};

}  // namespace
}  // namespace calbench::cli
