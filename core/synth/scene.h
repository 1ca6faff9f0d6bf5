// The world the generator builds before rendering: materials, objects (one
// organ instance each, with its label), their primitives, and records of
// every stem and truss so the ground truth can be written from the model
// itself rather than recovered from pixels. World frame: metres, z up
// (against gravity), the plant row runs along x, the camera looks roughly
// along +y.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/synth/primitives.h"
#include "cutpoint/synth/synth.h"

namespace cutpoint::synth {

struct Material {
  Eigen::Vector3f albedo{0.5f, 0.5f, 0.5f};  // display-space RGB in 0..1 under average light
  float specular = 0.f;                      // Blinn-Phong strength (white highlight)
  float shininess = 16.f;
  float texture_amplitude = 0.1f;  // relative brightness variation
  float texture_scale = 100.f;     // noise features per metre
  std::uint32_t texture_seed = 0;
  // Fruit shoulders: albedo blends toward `shoulder` where the surface faces up.
  Eigen::Vector3f shoulder{0.f, 0.f, 0.f};
  float shoulder_strength = 0.f;
};

// What an object is, for occlusion clean-up and visibility counts.
enum class Role : std::uint8_t { Background, Stem, Leaf, Fruit, Calyx, Peduncle, Pedicel, Support };

struct SceneObject {
  std::uint16_t label = kLabelBackground;
  int material = 0;
  Role role = Role::Background;
  int truss = -1;  // owning truss record, if any
  int group = -1;  // removal group: a whole leaf or a whole truss goes at once
  bool removed = false;
};

struct StemRecord {
  Eigen::Vector3d bottom, top;         // axis end points (world)
  Eigen::Vector3d through, direction;  // a point on the axis, unit axis towards the tip
  double radius = 0;
  int plant = 0;
  Eigen::Vector3d at(double along) const { return through + along * direction; }
  double distance(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - through;
    return (d - direction * d.dot(direction)).norm();
  }
};

struct TrussRecord {
  bool ripe = false;
  bool primary = false;  // the truss the camera was aimed at
  PeduncleKind kind = PeduncleKind::Vertical;
  std::string bin;  // binForLength(length)
  double length = 0, radius = 0, max_radius = 0;
  std::vector<Eigen::Vector3d> centerline;  // fruit top -> stem surface, world, dense
  std::vector<Eigen::Vector3d> tube_axis;   // what was rendered (extends into fruit and stem)
  Eigen::Vector3d fruit_center = Eigen::Vector3d::Zero(), fruit_top = Eigen::Vector3d::Zero();
  double fruit_radius = 0;
  int fruit_count = 0;
  int stem = -1;
  int peduncle_object = -1;
  int group = -1;
  bool removed = false;
};

struct CameraModel {
  Intrinsics intrinsics;
  Eigen::Matrix3f world_from_camera = Eigen::Matrix3f::Identity();  // columns: camera x, y, z in world
  Eigen::Vector3f center{0, 0, 0};
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;

  Eigen::Vector3f toCamera(const Eigen::Vector3f& world) const {
    return world_from_camera.transpose() * (world - center);
  }
  Eigen::Vector3d toCamera(const Eigen::Vector3d& world) const {
    return world_from_camera.transpose().cast<double>() * (world - center.cast<double>());
  }
  // Unit ray direction (world) through pixel (u, v) (pixel centres at integers).
  Eigen::Vector3f rayDirection(double u, double v) const;
  // Pixel of a world point; false if it is behind the camera.
  bool project(const Eigen::Vector3f& world, double& u, double& v) const;
};

struct Lighting {
  Eigen::Vector3f key_direction{0.3f, -0.4f, 0.86f};  // towards the light (world)
  float ambient = 0.8f, key = 0.55f, sky = 0.15f;
  // Dappled light: the canopy hides the key light and dims the ambient in
  // patches (world-space noise, features of about 1 / dapple_scale metres).
  float dapple_scale = 10.f;
  float ambient_dapple = 0.35f;  // ambient ranges over (1 - this .. 1)
  std::uint32_t dapple_seed = 0;
  Eigen::Vector3f background{0.85f, 0.86f, 0.88f};  // colour of rays that hit nothing
};

struct Scene {
  std::vector<Material> materials;
  std::vector<SceneObject> objects;
  std::vector<Primitive> primitives;
  std::vector<StemRecord> stems;
  std::vector<TrussRecord> trusses;
  CameraModel camera;
  Lighting lighting;
  int groups = 0;

  int addMaterial(const Material& m) {
    materials.push_back(m);
    return int(materials.size()) - 1;
  }
  int addObject(std::uint16_t label, int material, Role role, int group, int truss = -1) {
    SceneObject o;
    o.label = label;
    o.material = material;
    o.role = role;
    o.group = group;
    o.truss = truss;
    objects.push_back(o);
    return int(objects.size()) - 1;
  }
  int newGroup() { return groups++; }
  void add(const Primitive& p) { primitives.push_back(p); }
  // Drops the primitives of every removed object.
  void compact();
};

}  // namespace cutpoint::synth
