#include "cforb/synth/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace cforb::synth {
namespace {

constexpr double kNearM = 0.05;  // near plane: nothing in the worlds comes closer to a camera
// Outline tolerance in metres: adjacent triangles share edges, and float round-off must not open a pin-hole
// of sky between them; 0.1 mm of overlap is invisible.
constexpr float kEdgeSlackM = 1e-4f;

// log2 with the exponent bits plus a linear mantissa: continuous, monotonic, within 0.09 of log2. Only mip
// levels use it, where that error is a slight blur/sharpening, never a seam.
inline float FastLog2(float x) {
  uint32_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  const float exponent = static_cast<float>(static_cast<int>((bits >> 23) & 255u) - 127);
  bits = (bits & 0x007fffffu) | 0x3f800000u;
  float mantissa;
  std::memcpy(&mantissa, &bits, sizeof(mantissa));
  return exponent + (mantissa - 1.0f);
}

// One primitive prepared for one view: everything the per-pixel loop needs is linear in (u, v).
struct ViewPrim {
  const Primitive* prim = nullptr;
  float num = 0;                      // n . (o - C); hit depth t = num / den
  float den0 = 0, den_u = 0, den_v = 0;  // den = n . ray(u, v)
  float cx = 0, ex0 = 0, ex_u = 0, ex_v = 0;  // x = cx + t * (e_x . ray)
  float cy = 0, ey0 = 0, ey_u = 0, ey_v = 0;
  float lod_const = 0;                // -log2(f * texel size)
  float tex[6] = {0, 0, 0, 0, 0, 0};  // Primitive::tex_from_plane, row-major
  int u_lo = 0, u_hi = -1, v_lo = 0, v_hi = -1;
  std::array<float, 12> edges{};
  int num_edges = 0;
  float disc_r2 = 0;
};

struct Rays {
  Eigen::Vector3d r0, du, dv;  // world ray through pixel (u, v) = r0 + u du + v dv, camera z component 1
  Eigen::Vector3d center;
  Eigen::Matrix3d cam_from_world;
};

Rays MakeRays(const PinholeView& view) {
  Rays rays;
  const Eigen::Matrix3d R = view.world_from_cam.linear();
  rays.du = R.col(0) / view.f;
  rays.dv = R.col(1) / view.f;
  rays.r0 = R.col(2) - view.cu * rays.du - view.cv * rays.dv;
  rays.center = view.world_from_cam.translation();
  rays.cam_from_world = R.transpose();
  return rays;
}

// Screen bounding box of the primitive's corners clipped to z >= near (Sutherland-Hodgman on one plane).
bool ScreenBounds(const Primitive& prim, const PinholeView& view, const Rays& rays, ViewPrim* vp) {
  std::array<Eigen::Vector3d, 8> in_cam;
  for (int i = 0; i < prim.num_corners; ++i) in_cam[i] = rays.cam_from_world * (prim.corners[i] - rays.center);
  double umin = std::numeric_limits<double>::infinity(), umax = -umin, vmin = umin, vmax = -umin;
  int kept = 0;
  auto add = [&](const Eigen::Vector3d& p) {
    const double u = view.f * p.x() / p.z() + view.cu;
    const double v = view.f * p.y() / p.z() + view.cv;
    umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
    ++kept;
  };
  for (int i = 0; i < prim.num_corners; ++i) {
    const Eigen::Vector3d& a = in_cam[i];
    const Eigen::Vector3d& b = in_cam[(i + 1) % prim.num_corners];
    const bool a_in = a.z() >= kNearM;
    const bool b_in = b.z() >= kNearM;
    if (a_in) add(a);
    if (a_in != b_in) add(a + (b - a) * ((kNearM - a.z()) / (b.z() - a.z())));
  }
  if (kept == 0) return false;
  vp->u_lo = std::max(0, static_cast<int>(std::floor(std::max(umin, -1.0))));
  vp->u_hi = std::min(view.width - 1, static_cast<int>(std::ceil(std::min(umax, view.width + 1.0))));
  vp->v_lo = std::max(0, static_cast<int>(std::floor(std::max(vmin, -1.0))));
  vp->v_hi = std::min(view.height - 1, static_cast<int>(std::ceil(std::min(vmax, view.height + 1.0))));
  return vp->u_lo <= vp->u_hi && vp->v_lo <= vp->v_hi;
}

bool Prepare(const Primitive& prim, const PinholeView& view, const Rays& rays, ViewPrim* vp) {
  const Eigen::Vector3d& n = prim.normal;
  const double num = n.dot(prim.origin - rays.center);
  if (!prim.two_sided && num >= 0.0) return false;  // the camera is behind the visible side
  if (!ScreenBounds(prim, view, rays, vp)) return false;
  vp->prim = &prim;
  vp->num = static_cast<float>(num);
  vp->den0 = static_cast<float>(n.dot(rays.r0));
  vp->den_u = static_cast<float>(n.dot(rays.du));
  vp->den_v = static_cast<float>(n.dot(rays.dv));
  const Eigen::Vector3d c_minus_o = rays.center - prim.origin;
  vp->cx = static_cast<float>(prim.axis_x.dot(c_minus_o));
  vp->ex0 = static_cast<float>(prim.axis_x.dot(rays.r0));
  vp->ex_u = static_cast<float>(prim.axis_x.dot(rays.du));
  vp->ex_v = static_cast<float>(prim.axis_x.dot(rays.dv));
  vp->cy = static_cast<float>(prim.axis_y.dot(c_minus_o));
  vp->ey0 = static_cast<float>(prim.axis_y.dot(rays.r0));
  vp->ey_u = static_cast<float>(prim.axis_y.dot(rays.du));
  vp->ey_v = static_cast<float>(prim.axis_y.dot(rays.dv));
  vp->lod_const = static_cast<float>(-std::log2(view.f * prim.texel_m));
  for (int k = 0; k < 6; ++k) vp->tex[k] = static_cast<float>(prim.tex_from_plane(k / 3, k % 3));
  vp->num_edges = prim.num_edges;
  for (int k = 0; k < prim.num_edges; ++k) {
    for (int j = 0; j < 3; ++j) vp->edges[3 * k + j] = static_cast<float>(prim.edges[k][j]);
  }
  vp->disc_r2 = static_cast<float>(prim.disc_radius * prim.disc_radius);
  return true;
}

inline bool Inside(const ViewPrim& vp, float x, float y) {
  if (vp.disc_r2 > 0.0f) return x * x + y * y <= vp.disc_r2;
  for (int k = 0; k < vp.num_edges; ++k) {
    if (vp.edges[3 * k] * x + vp.edges[3 * k + 1] * y + vp.edges[3 * k + 2] < -kEdgeSlackM) return false;
  }
  return true;
}

struct GBuffer {
  cv::Mat1f depth, x, y, den;
  cv::Mat1i id;       // index into the view's prepared list, -1 for sky
  cv::Mat1i surface;  // Primitive::surface of that, -1 for sky: anti-aliasing runs where it changes
};

// Narrows [*u_begin, *u_end] on one row to the pixels that can pass Inside(), so a triangle does not test the
// empty half of its bounding box. For a hit at depth t > 0, edge k holds when K + t P(u) >= 0 (K the edge
// constant plus the slack, P linear in u); with 1/t = D(u) / num that is linear in u: alpha + beta u >= 0.
// Relaxed by 1e-5 of the magnitudes summed in it (the per-pixel test in floats errs by ~1e-7 of them) and padded
// by 2 px, the span holds every pixel that passes; each pixel in it still takes the exact test, so the image is
// the same as with the whole box. Returns false for an empty row.
bool EdgeSpan(const ViewPrim& vp, float den_row, float ex_row, float ey_row, int* u_begin, int* u_end) {
  constexpr double kPadPx = 2.0;
  constexpr double kRelativeTolerance = 1e-5;
  if (vp.num_edges == 0 || vp.disc_r2 > 0.0f || vp.num == 0.0f) return true;
  const double u_scale = std::max(std::abs(*u_begin), std::abs(*u_end)) + 1.0;
  const double inv_num = 1.0 / vp.num;
  double lo = *u_begin, hi = *u_end;
  for (int k = 0; k < vp.num_edges; ++k) {
    const double a = vp.edges[3 * k], b = vp.edges[3 * k + 1], c = vp.edges[3 * k + 2];
    const double constant = a * vp.cx + b * vp.cy + c + kEdgeSlackM;
    const double constant_size = std::abs(a * vp.cx) + std::abs(b * vp.cy) + std::abs(c) + kEdgeSlackM;
    const double alpha = constant * den_row * inv_num + a * ex_row + b * ey_row;
    const double beta = constant * vp.den_u * inv_num + a * vp.ex_u + b * vp.ey_u;
    const double size = constant_size * std::abs(den_row * inv_num) + std::abs(a * ex_row) + std::abs(b * ey_row) +
                        u_scale * (constant_size * std::abs(vp.den_u * inv_num) + std::abs(a * vp.ex_u) +
                                   std::abs(b * vp.ey_u));
    const double bound = -(alpha + kRelativeTolerance * size);  // alpha + beta u >= -tolerance: beta u >= bound
    if (beta > 0.0) {
      lo = std::max(lo, bound / beta - kPadPx);
    } else if (beta < 0.0) {
      hi = std::min(hi, bound / beta + kPadPx);
    } else if (bound > 0.0) {
      return false;
    }
  }
  if (!(lo <= hi)) return false;
  *u_begin = std::max(*u_begin, static_cast<int>(std::floor(lo)));
  *u_end = std::min(*u_end, static_cast<int>(std::ceil(hi)));
  return *u_begin <= *u_end;
}

void Rasterize(const std::vector<ViewPrim>& prims, GBuffer* g) {
  for (int p = 0; p < static_cast<int>(prims.size()); ++p) {
    const ViewPrim& vp = prims[p];
    const int surface = vp.prim->surface;
    for (int v = vp.v_lo; v <= vp.v_hi; ++v) {
      const float fv = static_cast<float>(v);
      const float den_row = vp.den0 + fv * vp.den_v;
      const float ex_row = vp.ex0 + fv * vp.ex_v;
      const float ey_row = vp.ey0 + fv * vp.ey_v;
      int u_begin = vp.u_lo, u_end = vp.u_hi;
      if (!EdgeSpan(vp, den_row, ex_row, ey_row, &u_begin, &u_end)) continue;
      float* depth = g->depth[v];
      for (int u = u_begin; u <= u_end; ++u) {
        const float fu = static_cast<float>(u);
        const float den = den_row + fu * vp.den_u;
        const float t = vp.num / den;
        if (!(t > static_cast<float>(kNearM) && t < depth[u])) continue;
        const float x = vp.cx + t * (ex_row + fu * vp.ex_u);
        const float y = vp.cy + t * (ey_row + fu * vp.ey_u);
        if (!Inside(vp, x, y)) continue;
        depth[u] = t;
        g->id(v, u) = p;
        g->surface(v, u) = surface;
        g->x(v, u) = x;
        g->y(v, u) = y;
        g->den(v, u) = den;
      }
    }
  }
}

// Intersects one sub-pixel ray (at fractional pixel (fu, fv)); returns the depth or +inf.
inline float Intersect(const ViewPrim& vp, float fu, float fv, float* x, float* y, float* den_out) {
  const float den = vp.den0 + fu * vp.den_u + fv * vp.den_v;
  const float t = vp.num / den;
  if (!(t > static_cast<float>(kNearM))) return std::numeric_limits<float>::infinity();
  *x = vp.cx + t * (vp.ex0 + fu * vp.ex_u + fv * vp.ex_v);
  *y = vp.cy + t * (vp.ey0 + fu * vp.ey_u + fv * vp.ey_v);
  if (!Inside(vp, *x, *y)) return std::numeric_limits<float>::infinity();
  *den_out = den;
  return t;
}

class Shader {
 public:
  Shader(const Scene& scene, const PinholeView& view, const Rays& rays) : scene_(scene), view_(view) {
    up_r0_ = static_cast<float>(scene.up_in_world.dot(rays.r0));
    up_du_ = static_cast<float>(scene.up_in_world.dot(rays.du));
    up_dv_ = static_cast<float>(scene.up_in_world.dot(rays.dv));
    // The ray through (u, v) has length sqrt(1 + a(u)^2 + b(v)^2), a = (u - cu) / f, b = (v - cv) / f: its column
    // part once per column (and sub-pixel column) instead of two divisions per ray, summed in the original
    // order (1 + a^2) + b^2 so the result is the same float.
    column_norm2_.resize(view.width);
    sub_column_norm2_.resize(3 * view.width);
    for (int u = 0; u < view.width; ++u) {
      column_norm2_[u] = ColumnNorm2(static_cast<float>(u));
      for (int sx = -1; sx <= 1; ++sx) {
        sub_column_norm2_[3 * u + sx + 1] = ColumnNorm2(static_cast<float>(u) + static_cast<float>(sx) / 3.0f);
      }
    }
  }

  // Radiance of a hit on `vp` at plane coordinates (x, y), depth t, den = n . ray, ray length `ray_norm`.
  float Surface(const ViewPrim& vp, float x, float y, float t, float den, float ray_norm) const {
    const Primitive& prim = *vp.prim;
    if (prim.texture < 0) return prim.offset;
    const float s = vp.tex[0] * x + vp.tex[1] * y + vp.tex[2];
    const float tt = vp.tex[3] * x + vp.tex[4] * y + vp.tex[5];
    // Pixel footprint on the plane: t / f across the ray and t / (f cos theta) along the slant, cos theta =
    // |den| / |ray|. Between the area-preserving (exponent 0.5) and the longest-axis (1.0) choice; 0.75 keeps
    // the grazing road from shimmering without smearing it.
    const float cos_theta = std::max(std::fabs(den) / ray_norm, 1e-3f);
    const float lod = FastLog2(t) + vp.lod_const - 0.75f * FastLog2(cos_theta);
    return prim.offset + prim.gain * scene_.textures[prim.texture]->Sample(s, tt, lod);
  }

  float Sky(float fu, float fv, float ray_norm) const {
    const float elevation = (up_r0_ + fu * up_du_ + fv * up_dv_) / ray_norm;
    return scene_.sky_horizon + scene_.sky_zenith_gain * elevation;
  }

  // The ray's length at a pixel centre (u, v), given RowNorm2(v), and at SuperSample()'s sub-pixel
  // (u + sx / 3, fv) given RowNorm2(fv).
  float PixelRayNorm(int u, float row_norm2) const { return std::sqrt(column_norm2_[u] + row_norm2); }
  float SubPixelRayNorm(int u, int sx, float row_norm2) const {
    return std::sqrt(sub_column_norm2_[3 * u + sx + 1] + row_norm2);
  }
  float RowNorm2(float fv) const {
    const float b = (fv - static_cast<float>(view_.cv)) / static_cast<float>(view_.f);
    return b * b;
  }

 private:
  float ColumnNorm2(float fu) const {
    const float a = (fu - static_cast<float>(view_.cu)) / static_cast<float>(view_.f);
    return 1.0f + a * a;
  }

  const Scene& scene_;
  const PinholeView& view_;
  float up_r0_, up_du_, up_dv_;
  std::vector<float> column_norm2_, sub_column_norm2_;
};

std::vector<ViewPrim> PrepareAll(const Scene& scene, const std::vector<int>& candidates, const PinholeView& view,
                                 const Rays& rays) {
  std::vector<ViewPrim> prims;
  prims.reserve(candidates.size());
  for (int index : candidates) {
    ViewPrim vp;
    if (Prepare(scene.primitives[index], view, rays, &vp)) prims.push_back(vp);
  }
  return prims;
}

GBuffer MakeGBuffer(const PinholeView& view) {
  GBuffer g;
  g.depth.create(view.height, view.width);
  g.depth.setTo(std::numeric_limits<float>::infinity());
  g.id.create(view.height, view.width);
  g.id.setTo(-1);
  g.surface.create(view.height, view.width);
  g.surface.setTo(-1);
  g.x.create(view.height, view.width);
  g.y.create(view.height, view.width);
  g.den.create(view.height, view.width);
  return g;
}

// 3x3 sub-pixel rays for a pixel on a primitive boundary, against the primitives seen in its 3x3 neighbourhood.
float SuperSample(const std::vector<ViewPrim>& prims, const GBuffer& g, const Shader& shader, int u, int v,
                  int width, int height) {
  int cand[9];
  int num_cand = 0;
  for (int dv = -1; dv <= 1; ++dv) {
    for (int du = -1; du <= 1; ++du) {
      const int uu = std::min(std::max(u + du, 0), width - 1);
      const int vv = std::min(std::max(v + dv, 0), height - 1);
      const int id = g.id(vv, uu);
      if (id >= 0 && std::find(cand, cand + num_cand, id) == cand + num_cand) cand[num_cand++] = id;
    }
  }
  float sum = 0.0f;
  for (int sy = -1; sy <= 1; ++sy) {
    const float fv = static_cast<float>(v) + static_cast<float>(sy) / 3.0f;
    const float row_norm2 = shader.RowNorm2(fv);
    for (int sx = -1; sx <= 1; ++sx) {
      const float fu = static_cast<float>(u) + static_cast<float>(sx) / 3.0f;
      const float ray_norm = shader.SubPixelRayNorm(u, sx, row_norm2);
      float best_t = std::numeric_limits<float>::infinity(), best_x = 0, best_y = 0, best_den = 0;
      int best = -1;
      for (int c = 0; c < num_cand; ++c) {
        float x, y, den;
        const float t = Intersect(prims[cand[c]], fu, fv, &x, &y, &den);
        if (t < best_t) best_t = t, best_x = x, best_y = y, best_den = den, best = cand[c];
      }
      sum += best < 0 ? shader.Sky(fu, fv, ray_norm)
                      : shader.Surface(prims[best], best_x, best_y, best_t, best_den, ray_norm);
    }
  }
  return sum / 9.0f;
}

}  // namespace

#ifdef CFORB_SYNTH_STATS
long g_edge_pixels = 0;
#endif

Primitive MakePolygon(const std::vector<Eigen::Vector3d>& vertices) {
  const int n = static_cast<int>(vertices.size());
  if (n < 3 || n > 4) throw std::invalid_argument("MakePolygon: 3 or 4 vertices");
  Primitive prim;
  prim.origin = vertices[0];
  prim.axis_x = (vertices[1] - vertices[0]).normalized();
  Eigen::Vector3d normal = (vertices[1] - vertices[0]).cross(vertices[2] - vertices[0]);
  if (n == 4) normal += (vertices[2] - vertices[0]).cross(vertices[3] - vertices[0]);
  prim.normal = normal.normalized();
  prim.axis_y = prim.normal.cross(prim.axis_x);
  std::array<Eigen::Vector2d, 4> xy;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = vertices[i] - prim.origin;
    xy[i] = Eigen::Vector2d(prim.axis_x.dot(d), prim.axis_y.dot(d));
    prim.corners[i] = vertices[i];
  }
  prim.num_corners = n;
  prim.num_edges = n;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d a = xy[i];
    const Eigen::Vector2d e = (xy[(i + 1) % n] - a).normalized();
    // Inside is to the left of a counter-clockwise edge: normal (-e_y, e_x), unit so the slack is in metres.
    prim.edges[i] = Eigen::Vector3d(-e.y(), e.x(), -(-e.y() * a.x() + e.x() * a.y()));
  }
  return prim;
}

Primitive MakeDisc(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double radius) {
  Primitive prim;
  prim.origin = center;
  prim.normal = normal.normalized();
  const Eigen::Vector3d helper =
      std::fabs(prim.normal.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  prim.axis_x = helper.cross(prim.normal).normalized();
  prim.axis_y = prim.normal.cross(prim.axis_x);
  prim.disc_radius = radius;
  prim.num_corners = 4;
  const double r = radius * 1.01;
  prim.corners[0] = center + r * (-prim.axis_x - prim.axis_y);
  prim.corners[1] = center + r * (prim.axis_x - prim.axis_y);
  prim.corners[2] = center + r * (prim.axis_x + prim.axis_y);
  prim.corners[3] = center + r * (-prim.axis_x + prim.axis_y);
  prim.two_sided = true;
  return prim;
}

void SetWorldTexture(const Eigen::Matrix<double, 2, 4>& tex_from_world, int texture_size, Primitive* prim) {
  const Eigen::Matrix<double, 2, 3> a = tex_from_world.leftCols<3>();
  Eigen::Matrix<double, 2, 3> m;
  m.col(0) = a * prim->axis_x;
  m.col(1) = a * prim->axis_y;
  m.col(2) = a * prim->origin + tex_from_world.col(3);
  // The texture wraps every `texture_size` texels at every mip level, so the constant may be reduced.
  for (int i = 0; i < 2; ++i) m(i, 2) -= std::floor(m(i, 2) / texture_size) * texture_size;
  prim->tex_from_plane = m;
}

void TransformPrimitive(const Eigen::Isometry3d& b_from_a, Primitive* prim) {
  const Eigen::Matrix3d R = b_from_a.linear();
  prim->origin = b_from_a * prim->origin;
  prim->axis_x = R * prim->axis_x;
  prim->axis_y = R * prim->axis_y;
  prim->normal = R * prim->normal;
  for (int i = 0; i < prim->num_corners; ++i) prim->corners[i] = b_from_a * prim->corners[i];
}

#ifdef CFORB_SYNTH_STATS
extern long g_edge_pixels;
#endif
void RenderRadiance(const Scene& scene, const std::vector<int>& candidates, const PinholeView& view,
                    cv::Mat1f* radiance) {
  const Rays rays = MakeRays(view);
  const std::vector<ViewPrim> prims = PrepareAll(scene, candidates, view, rays);
  GBuffer g = MakeGBuffer(view);
  Rasterize(prims, &g);

  const Shader shader(scene, view, rays);
  radiance->create(view.height, view.width);
  const int w = view.width, h = view.height;
  for (int v = 0; v < h; ++v) {
    const int* id = g.id[v];
    const int* sf = g.surface[v];
    const int* sf_below = g.surface[std::min(v + 1, h - 1)];
    const int* sf_above = g.surface[std::max(v - 1, 0)];
    const float* depth = g.depth[v];
    const float* x = g.x[v];
    const float* y = g.y[v];
    const float* den = g.den[v];
    float* out = (*radiance)[v];
    const float fv = static_cast<float>(v);
    const float row_norm2 = shader.RowNorm2(fv);
    for (int u = 0; u < w; ++u) {
      const int p = id[u];
      const int q = sf[u];
      const bool edge = (u > 0 && sf[u - 1] != q) || (u + 1 < w && sf[u + 1] != q) || sf_above[u] != q ||
                        sf_below[u] != q;
      const float fu = static_cast<float>(u);
      if (edge) {
#ifdef CFORB_SYNTH_STATS
        ++g_edge_pixels;
#endif
        out[u] = SuperSample(prims, g, shader, u, v, w, h);
      } else if (p < 0) {
        out[u] = shader.Sky(fu, fv, shader.PixelRayNorm(u, row_norm2));
      } else {
        out[u] = shader.Surface(prims[p], x[u], y[u], depth[u], den[u], shader.PixelRayNorm(u, row_norm2));
      }
    }
  }
}

void RenderDepth(const Scene& scene, const std::vector<int>& candidates, const PinholeView& view, cv::Mat1f* depth) {
  const Rays rays = MakeRays(view);
  const std::vector<ViewPrim> prims = PrepareAll(scene, candidates, view, rays);
  GBuffer g = MakeGBuffer(view);
  Rasterize(prims, &g);
  *depth = g.depth;
  depth->setTo(0.0f, g.id < 0);
}

}  // namespace cforb::synth
