#include "cutpoint/synth/render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "cutpoint/synth/noise.h"

namespace cutpoint::synth {
using Eigen::Vector3f;

namespace {

constexpr int kTile = 8;             // screen bin size (pixels)
constexpr float kNearPlane = 0.02f;  // m; boxes reaching behind this cover the whole screen
const Vector3f kUp(0, 0, 1);

// Per-tile lists of the primitives whose projected box overlaps the tile.
struct ScreenBins {
  int tiles_x = 0, tiles_y = 0;
  std::vector<int> start, items;  // CSR
  std::vector<int> planes;        // unbounded: tested for every pixel
};

ScreenBins binPrimitives(const Scene& scene) {
  const CameraModel& cam = scene.camera;
  const int w = cam.intrinsics.width, h = cam.intrinsics.height;
  ScreenBins bins;
  bins.tiles_x = (w + kTile - 1) / kTile;
  bins.tiles_y = (h + kTile - 1) / kTile;
  const int tiles = bins.tiles_x * bins.tiles_y;
  struct Range {
    int x0, y0, x1, y1;
  };
  std::vector<Range> ranges(scene.primitives.size(), Range{0, 0, -1, -1});
  std::vector<int> count(tiles + 1, 0);
  for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
    const Primitive& p = scene.primitives[i];
    if (p.shape == Shape::Plane) {
      bins.planes.push_back(int(i));
      continue;
    }
    const Aabb box = bounds(p);
    double u0 = 1e30, v0 = 1e30, u1 = -1e30, v1 = -1e30;
    int behind = 0;
    for (int k = 0; k < 8; ++k) {
      const Vector3f corner((k & 1) ? box.hi.x() : box.lo.x(), (k & 2) ? box.hi.y() : box.lo.y(),
                            (k & 4) ? box.hi.z() : box.lo.z());
      const Vector3f c = cam.toCamera(corner);
      if (c.z() < kNearPlane) {
        ++behind;
        continue;
      }
      const double u = cam.intrinsics.fx * c.x() / c.z() + cam.intrinsics.cx;
      const double v = cam.intrinsics.fy * c.y() / c.z() + cam.intrinsics.cy;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    if (behind == 8) continue;
    Range r;
    if (behind > 0) {
      r = {0, 0, bins.tiles_x - 1, bins.tiles_y - 1};
    } else {
      if (u1 < -1 || v1 < -1 || u0 > w || v0 > h) continue;
      r.x0 = std::clamp(int(std::floor((u0 - 1) / kTile)), 0, bins.tiles_x - 1);
      r.x1 = std::clamp(int(std::floor((u1 + 1) / kTile)), 0, bins.tiles_x - 1);
      r.y0 = std::clamp(int(std::floor((v0 - 1) / kTile)), 0, bins.tiles_y - 1);
      r.y1 = std::clamp(int(std::floor((v1 + 1) / kTile)), 0, bins.tiles_y - 1);
    }
    ranges[i] = r;
    for (int ty = r.y0; ty <= r.y1; ++ty)
      for (int tx = r.x0; tx <= r.x1; ++tx) ++count[ty * bins.tiles_x + tx + 1];
  }
  for (int t = 0; t < tiles; ++t) count[t + 1] += count[t];
  bins.start = count;
  bins.items.resize(count[tiles]);
  std::vector<int> fill(count.begin(), count.end() - 1);
  for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
    const Range& r = ranges[i];
    for (int ty = r.y0; ty <= r.y1; ++ty)
      for (int tx = r.x0; tx <= r.x1; ++tx) bins.items[fill[ty * bins.tiles_x + tx]++] = int(i);
  }
  return bins;
}

// Spatially smooth unit-variance noise: bilinear interpolation of a coarse
// grid of normal draws (scaled back up, interpolation shrinks the variance).
std::vector<float> smoothNoise(int w, int h, double cell_px, Rng& rng) {
  const int gw = int(std::ceil(w / cell_px)) + 2, gh = int(std::ceil(h / cell_px)) + 2;
  std::vector<float> grid(std::size_t(gw) * gh);
  for (float& g : grid) g = float(rng.normal());
  std::vector<float> out(std::size_t(w) * h);
  const float restore = 1.5f;
  for (int v = 0; v < h; ++v) {
    const double gy = v / cell_px;
    const int y0 = int(gy);
    const float fy = float(gy - y0);
    for (int u = 0; u < w; ++u) {
      const double gx = u / cell_px;
      const int x0 = int(gx);
      const float fx = float(gx - x0);
      auto g = [&](int x, int y) { return grid[std::size_t(y) * gw + x]; };
      const float top = g(x0, y0) + fx * (g(x0 + 1, y0) - g(x0, y0));
      const float bottom = g(x0, y0 + 1) + fx * (g(x0 + 1, y0 + 1) - g(x0, y0 + 1));
      out[std::size_t(v) * w + u] = restore * (top + fy * (bottom - top));
    }
  }
  return out;
}

struct Shaded {
  Vector3f color;
  float specular;
};

Shaded shade(const Scene& scene, const Primitive& prim, const Vector3f& pos, const Vector3f& normal,
             const Vector3f& view_dir) {
  const SceneObject& obj = scene.objects[prim.object];
  const Material& m = scene.materials[obj.material];
  const Lighting& light = scene.lighting;
  Vector3f albedo = m.albedo;
  if (m.texture_amplitude > 0.f) {
    const float n = fractalNoise(pos * m.texture_scale, m.texture_seed);
    albedo *= 1.f + m.texture_amplitude * (2.f * n - 1.f);
  }
  if (m.shoulder_strength > 0.f) {
    const float w = std::clamp((normal.dot(kUp) - 0.55f) / 0.45f, 0.f, 1.f) * m.shoulder_strength;
    albedo = albedo + w * (m.shoulder - albedo);
  }
  // Thin blades let light through: two-sided diffuse.
  const float ndl = normal.dot(light.key_direction);
  const float diffuse = prim.shape == Shape::Triangle ? 0.8f * std::abs(ndl) : std::max(0.f, ndl);
  const float sky = light.sky * (0.5f + 0.5f * normal.dot(kUp));
  float sun = 1.f, shade_ambient = 1.f;
  if (light.dapple_scale > 0.f) {
    const Vector3f q = pos * light.dapple_scale;
    sun = std::clamp((valueNoise(q, light.dapple_seed) - 0.45f) / 0.25f, 0.f, 1.f);
    const float deep = std::clamp((valueNoise(q * 0.7f, light.dapple_seed + 7) - 0.3f) / 0.4f, 0.f, 1.f);
    shade_ambient = 1.f - light.ambient_dapple * deep;
  }
  const float lit = light.ambient * shade_ambient + light.key * diffuse * sun + sky;
  float spec = 0.f;
  if (m.specular > 0.f && ndl > 0.f) {
    const Vector3f half = (light.key_direction - view_dir).normalized();
    spec = sun * m.specular * std::pow(std::max(0.f, normal.dot(half)), m.shininess);
  }
  return {albedo * lit + Vector3f::Constant(spec), spec};
}

}  // namespace

Hit castRay(const Scene& scene, const Ray& ray, float tmax) {
  Hit hit;
  hit.t = tmax;
  for (std::size_t i = 0; i < scene.primitives.size(); ++i)
    if (intersect(scene.primitives[i], ray, 1e-5f, hit)) hit.primitive = int(i);
  return hit;
}

RayCast castRays(const Scene& scene) {
  const CameraModel& cam = scene.camera;
  const int w = cam.intrinsics.width, h = cam.intrinsics.height;
  const ScreenBins bins = binPrimitives(scene);
  RayCast rc;
  rc.t.assign(std::size_t(w) * h, std::numeric_limits<float>::infinity());
  rc.primitive.assign(std::size_t(w) * h, -1);
  rc.normal.assign(std::size_t(w) * h, Vector3f::Zero());
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Ray ray{cam.center, cam.rayDirection(u, v)};
      Hit hit;
      const int tile = (v / kTile) * bins.tiles_x + (u / kTile);
      for (int k = bins.start[tile]; k < bins.start[tile + 1]; ++k) {
        const int i = bins.items[k];
        if (intersect(scene.primitives[i], ray, 1e-5f, hit)) hit.primitive = i;
      }
      // Planes last: behind a nearer hit their cut-out noise is never evaluated.
      for (int i : bins.planes)
        if (intersect(scene.primitives[i], ray, 1e-5f, hit)) hit.primitive = i;
      const std::size_t idx = std::size_t(v) * w + u;
      rc.t[idx] = hit.t;
      rc.primitive[idx] = hit.primitive;
      rc.normal[idx] = hit.normal;
    }
  }
  return rc;
}

RenderOutput render(const Scene& scene, const GeneratorParams& params, Rng& rng) {
  const CameraModel& cam = scene.camera;
  const Intrinsics& k = cam.intrinsics;
  const int w = k.width, h = k.height;
  const std::size_t n = std::size_t(w) * h;
  const RayCast rc = castRays(scene);

  // Shading and the noise-free depth.
  cv::Mat color(h, w, CV_32FC3);
  std::vector<float> z(n, 0.f), luminance(n, 0.f), incidence(n, 1.f), specular(n, 0.f);
  RenderOutput out;
  out.objects.assign(n, -1);
  out.flying.assign(n, false);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = std::size_t(v) * w + u;
      const Vector3f dir = cam.rayDirection(u, v);
      Vector3f c = scene.lighting.background;
      if (rc.primitive[i] >= 0) {
        const Primitive& prim = scene.primitives[rc.primitive[i]];
        const Vector3f pos = cam.center + rc.t[i] * dir;
        const Shaded s = shade(scene, prim, pos, rc.normal[i], dir);
        c = s.color;
        specular[i] = s.specular;
        incidence[i] = std::abs(rc.normal[i].dot(dir));
        out.objects[i] = prim.object;
        // Optical-axis depth: the unit ray's component along the camera z.
        z[i] = rc.t[i] * dir.dot(cam.world_from_camera.col(2));
        if (z[i] > params.max_range) z[i] = 0.f;  // too far for the emitter: no return
      }
      luminance[i] = 0.3f * c.x() + 0.59f * c.y() + 0.11f * c.z();
      color.at<cv::Vec3f>(v, u) = cv::Vec3f(c.x(), c.y(), c.z());
    }
  }

  // Colour: optics blur, exposure and white balance, sensor noise.
  if (params.blur_sigma_px > 0) cv::GaussianBlur(color, color, cv::Size(0, 0), params.blur_sigma_px);
  const float exposure = float(rng.uniform(0.88, 1.12));
  const float balance_b = float(rng.uniform(0.95, 1.05)), balance_r = float(rng.uniform(0.95, 1.05));
  const Vector3f balance(balance_r, 1.f, balance_b);
  out.cloud.width = w;
  out.cloud.height = h;
  out.cloud.points.assign(n, Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  out.cloud.colors.resize(n);
  out.cloud.labels.assign(n, kLabelBackground);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const cv::Vec3f c = color.at<cv::Vec3f>(v, u);
      Rgb& rgb = out.cloud.colors[std::size_t(v) * w + u];
      for (int ch = 0; ch < 3; ++ch) {
        const double value = 255.0 * c[ch] * exposure * balance[ch] + params.color_noise * rng.normal();
        rgb[ch] = std::uint8_t(std::clamp(std::lround(value), 0L, 255L));
      }
    }
  }

  // Depth edges: drop or mix ("flying pixels") on both sides of a jump.
  std::vector<float> measured = z;
  auto valid = [&](int u, int v) { return z[std::size_t(v) * w + u] > 0.f; };
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = std::size_t(v) * w + u;
      if (!valid(u, v)) continue;
      float other = 0.f, jump = 0.f;
      bool beside_no_return = false;
      const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
      for (int d = 0; d < 4; ++d) {
        const int uu = u + du[d], vv = v + dv[d];
        if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
        if (!valid(uu, vv)) {
          beside_no_return = true;
          continue;
        }
        const float zn = z[std::size_t(vv) * w + uu];
        if (std::abs(zn - z[i]) > jump) jump = std::abs(zn - z[i]), other = zn;
      }
      if (jump <= params.edge_jump_m + params.edge_jump_rel * z[i]) {
        // Against a background with no return there is nothing to mix with.
        if (beside_no_return && rng.uniform() < params.edge_dropout_near) measured[i] = 0.f;
        continue;
      }
      const bool near_side = z[i] < other;
      const double drop = near_side ? params.edge_dropout_near : params.edge_dropout_far;
      const double fly = near_side ? params.edge_flying_near : params.edge_flying_far;
      const double roll = rng.uniform();
      if (roll < drop) {
        measured[i] = 0.f;
      } else if (roll < drop + fly) {
        measured[i] = z[i] + float(rng.uniform(0.1, 0.9)) * (other - z[i]);
        out.flying[i] = true;
      }
    }
  }

  // Per-pixel dropouts, noise growing with z^2, quantisation.
  const std::vector<float> smooth = smoothNoise(w, h, params.noise_correlation_px, rng);
  const double white_share = std::sqrt(std::max(0.0, 1.0 - params.noise_correlated * params.noise_correlated));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = std::size_t(v) * w + u;
      const int obj = out.objects[i];
      out.cloud.labels[i] = (obj >= 0 && !out.flying[i]) ? scene.objects[obj].label : std::uint16_t(kLabelBackground);
      double depth = measured[i];
      const double draw = rng.uniform(), white = rng.normal();
      if (depth <= 0.0) continue;
      double p_drop = params.dropout_rate;
      if (luminance[i] < params.dark_luminance) p_drop = std::max(p_drop, params.dark_dropout);
      if (incidence[i] < params.grazing_cos)
        p_drop = std::max(p_drop, params.grazing_dropout * (1.0 - incidence[i] / params.grazing_cos));
      if (specular[i] > params.specular_level) p_drop = std::max(p_drop, params.specular_dropout);
      if (draw < p_drop) continue;
      const double sigma = params.noise_k * depth * depth;
      depth += sigma * (white_share * white + params.noise_correlated * smooth[i]);
      depth = std::round(depth / params.depth_unit) * params.depth_unit;
      if (depth < params.min_range || depth > params.max_range) continue;
      out.cloud.points[i] = Vector3f(float((u - k.cx) / k.fx * depth), float((v - k.cy) / k.fy * depth), float(depth));
    }
  }
  return out;
}

}  // namespace cutpoint::synth
