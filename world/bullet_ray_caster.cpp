// Reference ray casting with Bullet's ray-triangle code over the shared triangle mesh.
#include <btBulletCollisionCommon.h>

#include <Eigen/Geometry>
#include <memory>

#include "world/ray_caster_backends.hpp"

namespace ugvmav::world::detail {
namespace {

constexpr int kStaticIndex = -2;  // user index of the static world's collision object

// A mesh held in the layout Bullet reads (it does not copy the arrays).
struct BulletMesh {
  std::vector<btScalar> vertices;
  std::vector<int> indices;
  std::vector<int> source;
  std::unique_ptr<btTriangleIndexVertexArray> array;
  std::unique_ptr<btBvhTriangleMeshShape> shape;
  std::unique_ptr<btCollisionObject> object;

  BulletMesh(const TriangleMesh& mesh, int user_index) : source(mesh.source) {
    for (const Eigen::Vector3f& vertex : mesh.vertices) {
      vertices.insert(vertices.end(), {vertex.x(), vertex.y(), vertex.z()});
    }
    for (const auto& triangle : mesh.triangles) {
      for (const std::uint32_t index : triangle) indices.push_back(static_cast<int>(index));
    }
    array = std::make_unique<btTriangleIndexVertexArray>(
        static_cast<int>(mesh.triangles.size()), indices.data(), 3 * static_cast<int>(sizeof(int)),
        static_cast<int>(mesh.vertices.size()), vertices.data(),
        3 * static_cast<int>(sizeof(btScalar)));
    shape = std::make_unique<btBvhTriangleMeshShape>(array.get(), true);
    object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(shape.get());
    object->setUserIndex(user_index);
  }
};

// The closest triangle along a ray, from the triangles Bullet's BVH hands over. The test itself
// is Moeller-Trumbore in double precision with no edge tolerance: Bullet's own
// btTriangleRaycastCallback widens triangles by an area-scaled tolerance (millimetres on large
// triangles), which would make the reference disagree with Embree at edges.
struct ClosestTriangle : btTriangleCallback {
  Eigen::Vector3d origin;     // ray start (the mesh's frame)
  Eigen::Vector3d direction;  // ray end - start
  double best = 1.0;          // fraction of the segment of the closest hit so far
  int triangle = -1;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();

  void processTriangle(btVector3* corners, int, int triangle_index) override {
    const Eigen::Vector3d a(corners[0].x(), corners[0].y(), corners[0].z());
    const Eigen::Vector3d b(corners[1].x(), corners[1].y(), corners[1].z());
    const Eigen::Vector3d c(corners[2].x(), corners[2].y(), corners[2].z());
    const Eigen::Vector3d edge1 = b - a, edge2 = c - a;
    const Eigen::Vector3d p = direction.cross(edge2);
    const double determinant = edge1.dot(p);
    if (determinant == 0.0) return;  // parallel
    const double inverse = 1.0 / determinant;
    const Eigen::Vector3d s = origin - a;
    const double u = s.dot(p) * inverse;
    if (u < 0.0 || u > 1.0) return;
    const Eigen::Vector3d q = s.cross(edge1);
    const double v = direction.dot(q) * inverse;
    if (v < 0.0 || u + v > 1.0) return;
    const double t = edge2.dot(q) * inverse;
    if (t <= 0.0 || t >= best) return;
    best = t;
    triangle = triangle_index;
    normal = edge1.cross(edge2);
  }
};

class BulletRayCaster final : public RayCaster {
 public:
  explicit BulletRayCaster(const TriangleMesh& mesh) : static_mesh_(mesh, kStaticIndex) {
    btTransform identity;
    identity.setIdentity();
    static_mesh_.object->setWorldTransform(identity);
  }

  RayCasterBackend backend() const override { return RayCasterBackend::Bullet; }

  void setRobotBodies(const std::vector<RobotBody>& bodies) override {
    if (bodies.size() != bodies_.size()) robots_.clear();
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const bool same_shape =
          i < bodies_.size() && robots_.size() > i && bodies_[i].radius == bodies[i].radius &&
          bodies_[i].z_max - bodies_[i].z_min == bodies[i].z_max - bodies[i].z_min;
      if (!same_shape) {
        if (robots_.size() <= i) robots_.resize(i + 1);
        robots_[i] = std::make_unique<BulletMesh>(robotBodyMesh(bodies[i]), static_cast<int>(i));
      }
      btTransform transform;
      transform.setIdentity();
      transform.setOrigin(btVector3(static_cast<btScalar>(bodies[i].position.x()),
                                    static_cast<btScalar>(bodies[i].position.y()),
                                    static_cast<btScalar>(bodies[i].z_min)));
      transform.setRotation(btQuaternion(btVector3(0, 0, 1), static_cast<btScalar>(bodies[i].yaw)));
      robots_[i]->object->setWorldTransform(transform);
    }
    bodies_ = bodies;
  }

  void cast(const Ray* rays, std::size_t count, RayHit* hits, int ignore_robot) const override {
    for (std::size_t i = 0; i < count; ++i) {
      const Ray& ray = rays[i];
      const Eigen::Vector3f from = ray.origin + ray.range_min * ray.direction;
      const Eigen::Vector3f to = ray.origin + ray.range_max * ray.direction;
      const btVector3 from_world(from.x(), from.y(), from.z()), to_world(to.x(), to.y(), to.z());
      ClosestTriangle callback;
      const BulletMesh* hit_mesh = nullptr;
      Eigen::Vector3d hit_normal = Eigen::Vector3d::Zero();
      int hit_triangle = -1;
      // Each mesh is tested in its own frame; the closest fraction carries over between meshes.
      auto test = [&](const BulletMesh& mesh) {
        const btTransform& transform = mesh.object->getWorldTransform();
        const btVector3 from_local = transform.invXform(from_world);
        const btVector3 to_local = transform.invXform(to_world);
        callback.origin = Eigen::Vector3d(from_local.x(), from_local.y(), from_local.z());
        callback.direction =
            Eigen::Vector3d(to_local.x(), to_local.y(), to_local.z()) - callback.origin;
        callback.triangle = -1;
        mesh.shape->performRaycast(&callback, from_local, to_local);
        if (callback.triangle < 0) return;
        hit_mesh = &mesh;
        hit_triangle = callback.triangle;
        const btVector3 normal_world =
            transform.getBasis() * btVector3(static_cast<btScalar>(callback.normal.x()),
                                             static_cast<btScalar>(callback.normal.y()),
                                             static_cast<btScalar>(callback.normal.z()));
        hit_normal = Eigen::Vector3d(normal_world.x(), normal_world.y(), normal_world.z());
      };
      test(static_mesh_);
      for (std::size_t r = 0; r < robots_.size(); ++r) {
        if (static_cast<int>(r) != ignore_robot) test(*robots_[r]);
      }
      RayHit& hit = hits[i];
      hit = RayHit{};
      if (hit_mesh == nullptr) continue;
      const double length = static_cast<double>(ray.range_max) - ray.range_min;
      hit.range = static_cast<float>(ray.range_min + callback.best * length);
      hit.point = ray.origin + hit.range * ray.direction;
      hit.normal = facingNormal(hit_normal.cast<float>(), ray.direction);
      if (hit_mesh == &static_mesh_) {
        hit.kind = HitKind::Static;
        hit.index = static_mesh_.source[static_cast<std::size_t>(hit_triangle)];
      } else {
        hit.kind = HitKind::Robot;
        hit.index = hit_mesh->object->getUserIndex();
      }
    }
  }

 private:
  BulletMesh static_mesh_;
  std::vector<std::unique_ptr<BulletMesh>> robots_;
  std::vector<RobotBody> bodies_;
};

}  // namespace

std::unique_ptr<RayCaster> makeBulletRayCaster(const TriangleMesh& static_mesh) {
  return std::make_unique<BulletRayCaster>(static_mesh);
}

}  // namespace ugvmav::world::detail
