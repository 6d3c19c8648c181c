#include "sim/world/world.hpp"

#include <stdexcept>

namespace navgraph::sim {

const MaterialProperties& PropertiesOf(Material m) {
  // Diffuse albedos at 905 nm after the LIDAR reflectance literature (asphalt 0.05–0.15,
  // concrete 0.25–0.4, vegetation 0.4–0.6 in the near infrared, road paint retro-reflects);
  // see docs/simulator.md. Dropout: the share of firings with no echo at normal incidence.
  static constexpr MaterialProperties kTable[] = {
      {0.10f, 0.00f, 0.02f},  // kAsphalt
      {0.30f, 0.00f, 0.00f},  // kPaving
      {0.35f, 0.00f, 0.00f},  // kConcrete
      {0.50f, 0.00f, 0.01f},  // kGrass
      {0.22f, 0.00f, 0.01f},  // kGravel
      {0.55f, 0.40f, 0.00f},  // kPaint
      {0.40f, 0.00f, 0.00f},  // kFacade
      {0.05f, 0.00f, 0.60f},  // kGlass
      {0.25f, 0.00f, 0.00f},  // kBark
      {0.45f, 0.00f, 0.10f},  // kFoliage
      {0.50f, 0.10f, 0.00f},  // kMetal
      {0.30f, 0.00f, 0.00f},  // kWood
      {0.30f, 0.05f, 0.02f},  // kCarPaint
      {0.06f, 0.00f, 0.15f},  // kClothDark
      {0.45f, 0.00f, 0.00f},  // kClothLight
      {0.35f, 0.00f, 0.00f},  // kSkin
  };
  static_assert(std::size(kTable) == static_cast<size_t>(Material::kCount));
  const auto i = static_cast<size_t>(m);
  if (i >= std::size(kTable)) throw std::out_of_range("sim::PropertiesOf: unknown material");
  return kTable[i];
}

void WorldMesh::AddTriangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                            const Eigen::Vector3f& c, uint16_t l, uint32_t id, Material m) {
  const auto base = static_cast<uint32_t>(vertices.size());
  vertices.push_back(a);
  vertices.push_back(b);
  vertices.push_back(c);
  triangles.push_back({base, base + 1, base + 2});
  label.push_back(l);
  instance.push_back(id);
  material.push_back(m);
}

void WorldMesh::Append(const WorldMesh& other) {
  const auto base = static_cast<uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles)
    triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  label.insert(label.end(), other.label.begin(), other.label.end());
  instance.insert(instance.end(), other.instance.begin(), other.instance.end());
  material.insert(material.end(), other.material.begin(), other.material.end());
}

}  // namespace navgraph::sim
