#include "world/render_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "world/geometry.hpp"
#include "world/ray_caster_backends.hpp"
#include "world/textures.hpp"
#include "world/triangle_mesh.hpp"

namespace ugvmav::world::detail {
namespace {

// Texture coordinates and layer of a static triangle from what it belongs to.
Material wallMaterial(int solid_index) {
  const std::uint32_t h = static_cast<std::uint32_t>(solid_index) * 2654435761u;
  switch ((h >> 8) % 3) {
    case 0:
      return Material::WallPosters;
    case 1:
      return Material::WallBoard;
    default:
      return Material::WallPlain;
  }
}

void appendTriangle(std::vector<Vertex>& out, const Eigen::Vector3d corners[3],
                    const Eigen::Vector2d uv[3], int layer) {
  Eigen::Vector3d normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
  const double length = normal.norm();
  normal = length > 0 ? Eigen::Vector3d(normal / length) : Eigen::Vector3d::UnitZ();
  for (int k = 0; k < 3; ++k) {
    Vertex vertex;
    for (int c = 0; c < 3; ++c) {
      vertex.position[c] = static_cast<float>(corners[k][c]);
      vertex.normal[c] = static_cast<float>(normal[c]);
    }
    vertex.texcoord[0] = static_cast<float>(uv[k].x());
    vertex.texcoord[1] = static_cast<float>(uv[k].y());
    vertex.texcoord[2] = static_cast<float>(layer);
    out.push_back(vertex);
  }
}

}  // namespace

std::vector<Vertex> staticVertices(const Scene& scene) {
  const std::vector<Solid> solids = sceneSolids(scene);
  const TriangleMesh mesh = staticWorldMesh(scene, solids);
  std::vector<Vertex> out, floor;
  out.reserve(mesh.triangles.size() * 3);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    Eigen::Vector3d corners[3];
    for (int k = 0; k < 3; ++k) corners[k] = mesh.vertices[mesh.triangles[t][k]].cast<double>();
    const Eigen::Vector3d normal =
        (corners[1] - corners[0]).cross(corners[2] - corners[0]).normalized();
    const bool horizontal = std::abs(normal.z()) > 0.7;
    const int source = mesh.source[t];
    Material material = Material::Carpet;
    int layer = -1;  // the texture layer, when not the material's own
    const Solid* solid = source >= 0 ? &solids[static_cast<std::size_t>(source)] : nullptr;
    double tile = 1.0;       // m of surface per texture
    bool whole_top = false;  // the texture once over the solid's top (desks, boxes)
    if (solid != nullptr) {
      switch (solid->source) {
        case SolidSource::OuterWall:
        case SolidSource::Wall:
          material = horizontal ? Material::WallPlain : wallMaterial(source);
          tile = 2.5;
          break;
        case SolidSource::MapCells:
          material = Material::MapWall;
          break;
        case SolidSource::Object: {
          const SceneObject& object = scene.objects[static_cast<std::size_t>(solid->source_index)];
          if (object.type == ObjectType::Desk) {
            const bool top = horizontal && normal.z() > 0 && solid->z_max >= object.height - 1e-9;
            material = top ? Material::DeskTop : Material::DeskSide;
            whole_top = top && solid->shape == SolidShape::Box;
            if (top) layer = deskTopLayer(solid->source_index);
          } else if (object.type == ObjectType::Box) {
            material = Material::Cardboard;
            whole_top = horizontal && solid->shape == SolidShape::Box;
          } else {
            material = Material::Bin;
          }
          break;
        }
      }
    }
    Eigen::Vector2d uv[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = corners[k];
      if (whole_top) {
        const Eigen::Vector2d local =
            Eigen::Rotation2Dd(-solid->yaw) * (p.head<2>() - solid->center);
        uv[k] = Eigen::Vector2d(0.5 + 0.5 * local.x() / std::max(solid->half_size.x(), 1e-6),
                                0.5 - 0.5 * local.y() / std::max(solid->half_size.y(), 1e-6));
      } else if (horizontal) {
        uv[k] = Eigen::Vector2d(p.x() / tile, -p.y() / tile);
      } else {
        // Along the face's horizontal direction, u in tiles; v down from the top (row 0). A
        // painted wall's texture spans a 2.5 m high wall (skirting at the floor; a lower wall
        // shows its lower part), anything else repeats every `tile` m down from its top.
        const Eigen::Vector2d along(-normal.y(), normal.x());
        const double u = along.normalized().dot(p.head<2>()) / tile;
        const bool painted = material == Material::WallPosters || material == Material::WallBoard ||
                             material == Material::WallPlain;
        const double top = solid != nullptr ? solid->z_max : 0.0;
        uv[k] = Eigen::Vector2d(u, painted ? 1.0 - p.z() / 2.5 : (top - p.z()) / tile);
      }
    }
    appendTriangle(solid != nullptr ? out : floor, corners, uv,
                   layer >= 0 ? layer : static_cast<int>(material));
  }
  // The floor last: most of it lies behind walls and desks, and fragments that fail the depth
  // test early cost nothing to shade.
  out.insert(out.end(), floor.begin(), floor.end());
  return out;
}

std::vector<Vertex> robotVertices(const std::vector<RenderRobot>& robots,
                                  std::vector<std::pair<int, int>>& ranges) {
  std::vector<Vertex> out;
  ranges.clear();
  for (const RenderRobot& robot : robots) {
    const int first = static_cast<int>(out.size());
    const TriangleMesh mesh = detail::robotBodyMesh(robot.body);
    const double height = std::max(robot.body.z_max - robot.body.z_min, 1e-6);
    const Eigen::Rotation2Dd rotation(robot.body.yaw);
    const bool mav = robot.type == RobotType::Mav;
    for (const auto& triangle : mesh.triangles) {
      Eigen::Vector3d corners[3], local[3];
      for (int k = 0; k < 3; ++k) {
        local[k] = mesh.vertices[triangle[k]].cast<double>();
        const Eigen::Vector2d xy = robot.body.position + rotation * local[k].head<2>();
        corners[k] = Eigen::Vector3d(xy.x(), xy.y(), robot.body.z_min + local[k].z());
      }
      const bool bottom = local[0].z() < 1e-9 && local[1].z() < 1e-9 && local[2].z() < 1e-9;
      const bool top = local[0].z() > height - 1e-9 && local[1].z() > height - 1e-9 &&
                       local[2].z() > height - 1e-9;
      int layer = static_cast<int>(mav ? Material::MavBody : Material::UgvBody);
      Eigen::Vector2d uv[3];
      if (bottom && mav && robot.marker_size > 0.0) {
        layer = markerLayer(robot.marker_id);
        for (int k = 0; k < 3; ++k) {
          // Marker frame (MarkerTracker): x forward, z down (its normal, towards a viewer
          // below), y = z x x = the body's right. Seen from below, x right and y up (ArUco's
          // convention): the texture's columns run along +x, its top row lies at +y.
          uv[k] = Eigen::Vector2d(0.5 + local[k].x() / robot.marker_size,
                                  0.5 + local[k].y() / robot.marker_size);
        }
      } else if (top || bottom) {
        for (int k = 0; k < 3; ++k)
          uv[k] = Eigen::Vector2d(0.5 + 0.5 * local[k].x() / robot.body.radius,
                                  0.5 - 0.5 * local[k].y() / robot.body.radius);
      } else {
        // Around the side: the angle of the face's first corner, so a face does not wrap.
        const double angle0 = std::atan2(local[0].y(), local[0].x());
        for (int k = 0; k < 3; ++k) {
          double angle = std::atan2(local[k].y(), local[k].x());
          if (angle - angle0 > M_PI) angle -= 2 * M_PI;
          if (angle0 - angle > M_PI) angle += 2 * M_PI;
          uv[k] = Eigen::Vector2d(2.0 * angle / (2 * M_PI), 1.0 - local[k].z() / height);
        }
      }
      appendTriangle(out, corners, uv, layer);
    }
    ranges.emplace_back(first, static_cast<int>(out.size()) - first);
  }
  return out;
}

}  // namespace ugvmav::world::detail
