#include "planner/camera_aerial_source.hpp"

#include <stdexcept>
#include <string>

#include "sensors/camera_params.hpp"

namespace ugvmav::planner {

CameraAerialSource::CameraAerialSource(const world::Scene& scene,
                                       const sensors::SensorConfig& sensors,
                                       const robots::Fleet& fleet,
                                       const CameraMappingParams& params, std::uint64_t seed)
    : params_(params), marker_(sensors.defaults.marker) {
  try {
    renderer_ = std::make_unique<world::Renderer>(scene);
  } catch (const world::RenderError& error) {
    throw std::runtime_error(
        std::string("planner.aerial_source: camera renders the MAVs' down cameras, and no "
                    "renderer could be made: ") +
        error.what());
  }
  robots_ = sensors::renderRobots(scene, sensors, fleet.robotBodies());
  mavs_.resize(fleet.agents().size());
  for (std::size_t i = 0; i < fleet.agents().size(); ++i) {
    const robots::Agent& agent = *fleet.agents()[i];
    if (agent.kind() != robots::RobotKind::Mav) continue;
    Mav& mav = mavs_[i];
    mav.camera = std::make_unique<sensors::Camera>(sensors::CameraKind::Down,
                                                   agent.spec().sensors.camera_down);
    mav.mapper = std::make_unique<OnlineCameraMapper>(mav.camera->intrinsics(), params);
    mav.rng = world::Rng::stream(seed, agent.spec().name, "camera_down");
  }
}

CameraAerialSource::~CameraAerialSource() = default;

CameraMapUpdate CameraAerialSource::frame(const robots::Fleet& fleet, int index, double stamp) {
  Mav& mav = mavs_.at(static_cast<std::size_t>(index));
  if (!mav.mapper) return {};
  const robots::Agent& agent = *fleet.agents()[static_cast<std::size_t>(index)];
  // The robots where they are now; the MAV's own body is left out of its frame.
  const std::vector<world::RobotBody> bodies = fleet.robotBodies();
  for (std::size_t k = 0; k < robots_.size() && k < bodies.size(); ++k) robots_[k].body = bodies[k];
  renderer_->setRobots(robots_);
  const Eigen::Isometry3d X_WC =
      sensors::cameraOpticalPose(sensors::CameraKind::Down, agent.pose(), marker_);
  world::RenderedFrame image;
  mav.camera->capture(*renderer_, X_WC, agent.spec().robot_index, mav.rng, image);
  // The IMU gives roll and pitch: gravity in the optical frame. The position is the estimate's.
  const Eigen::Vector3d gravity = X_WC.rotation().transpose() * -Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d estimated =
      sensors::cameraOpticalPose(sensors::CameraKind::Down, agent.estimate().pose(), marker_)
          .translation();
  return mav.mapper->addFrame(image, stamp, gravity, estimated, X_WC);
}

void CameraAerialSource::pause(int index) {
  Mav& mav = mavs_.at(static_cast<std::size_t>(index));
  if (mav.mapper) mav.mapper->endSegment();
}

void CameraAerialSource::pauseAll() {
  for (Mav& mav : mavs_)
    if (mav.mapper) mav.mapper->endSegment();
}

CameraMappingTotals CameraAerialSource::totals() const {
  CameraMappingTotals sum;
  for (const Mav& mav : mavs_) {
    if (!mav.mapper) continue;
    const CameraMappingTotals& t = mav.mapper->totals();
    sum.frames += t.frames;
    sum.segments += t.segments;
    sum.keyframes += t.keyframes;
    sum.points += t.points;
    sum.scale_errors.insert(sum.scale_errors.end(), t.scale_errors.begin(), t.scale_errors.end());
    sum.placement_errors.insert(sum.placement_errors.end(), t.placement_errors.begin(),
                                t.placement_errors.end());
  }
  return sum;
}

}  // namespace ugvmav::planner
