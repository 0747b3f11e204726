#include "gco/volume.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace gco {

namespace {

using Vec = Eigen::Vector3d;

/// One face of a convex polyhedron: its vertices in order around the face and its outward normal.
struct Face {
  std::vector<Vec> vertices;
  Vec normal;
};

std::string describe(const char* what, const OrientedBox& box) {
  std::string s = what;
  if (!box.name.empty()) s += " '" + box.name + "'";
  return s;
}

/// The six faces of a box in world coordinates, counter-clockwise seen from outside.
std::vector<Face> box_faces(const OrientedBox& box) {
  const Eigen::Matrix3d R = box.pose.orientation.normalized().toRotationMatrix();
  const Vec h = box.size / 2.0;
  auto corner = [&](double sx, double sy, double sz) {
    return Vec(box.pose.position + R * Vec(sx * h.x(), sy * h.y(), sz * h.z()));
  };
  std::vector<Face> faces;
  faces.reserve(6);
  // For axis k and sign s, the face's four corners in a consistent winding.
  for (int k = 0; k < 3; ++k) {
    const int u = (k + 1) % 3, v = (k + 2) % 3;
    for (double s : {-1.0, 1.0}) {
      Face f;
      f.normal = s * R.col(k);
      std::array<std::array<double, 2>, 4> uv = {{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};
      for (const auto& p : uv) {
        double c[3];
        c[k] = s;
        c[u] = p[0];
        c[v] = s > 0 ? p[1] : -p[1];
        f.vertices.push_back(corner(c[0], c[1], c[2]));
      }
      faces.push_back(std::move(f));
    }
  }
  return faces;
}

/// Clips the closed convex polyhedron `faces` by the half-space n·x ≤ d, closing it with a cap.
/// Returns false when nothing is left.
bool clip(std::vector<Face>& faces, const Vec& n, double d, double eps) {
  double max_dist = -INFINITY, min_dist = INFINITY;
  for (const Face& f : faces) {
    for (const Vec& p : f.vertices) {
      const double s = n.dot(p) - d;
      max_dist = std::max(max_dist, s);
      min_dist = std::min(min_dist, s);
    }
  }
  if (max_dist <= eps) return true;    // wholly inside: unchanged (also avoids doubling a
                                       // face that lies on the plane)
  if (min_dist >= -eps) return false;  // wholly outside, or touching only
  std::vector<Face> out;
  out.reserve(faces.size() + 1);
  std::vector<Vec> on_plane;
  for (const Face& f : faces) {
    Face g;
    g.normal = f.normal;
    const std::size_t m = f.vertices.size();
    for (std::size_t i = 0; i < m; ++i) {
      const Vec& p = f.vertices[i];
      const Vec& q = f.vertices[(i + 1) % m];
      const double sp = n.dot(p) - d, sq = n.dot(q) - d;
      if (sp <= eps) {
        g.vertices.push_back(p);
        if (sp >= -eps) on_plane.push_back(p);
      }
      if ((sp < -eps && sq > eps) || (sp > eps && sq < -eps)) {
        const Vec x = p + (q - p) * (sp / (sp - sq));
        g.vertices.push_back(x);
        on_plane.push_back(x);
      }
    }
    if (g.vertices.size() >= 3) out.push_back(std::move(g));
  }
  // The cap: the cut points are the vertices of a convex polygon on the plane; order them by
  // angle about their centroid (duplicates from adjacent faces collapse to zero-length edges).
  if (on_plane.size() >= 3) {
    Vec c = Vec::Zero();
    for (const Vec& p : on_plane) c += p;
    c /= static_cast<double>(on_plane.size());
    const Vec a = (std::abs(n.x()) < 0.9 ? Vec::UnitX() : Vec::UnitY()).cross(n).normalized();
    const Vec b = n.cross(a);
    std::sort(on_plane.begin(), on_plane.end(), [&](const Vec& p, const Vec& q) {
      return std::atan2(b.dot(p - c), a.dot(p - c)) < std::atan2(b.dot(q - c), a.dot(q - c));
    });
    out.push_back(Face{std::move(on_plane), n});
  }
  faces = std::move(out);
  return !faces.empty();
}

/// Volume of a closed convex polyhedron by the divergence theorem, about the vertex centroid.
double polyhedron_volume(const std::vector<Face>& faces) {
  Vec c = Vec::Zero();
  std::size_t count = 0;
  for (const Face& f : faces) {
    for (const Vec& p : f.vertices) c += p;
    count += f.vertices.size();
  }
  if (count == 0) return 0.0;
  c /= static_cast<double>(count);
  double volume = 0.0;
  for (const Face& f : faces) {
    Vec area = Vec::Zero();
    const std::size_t m = f.vertices.size();
    for (std::size_t i = 1; i + 1 < m; ++i) {
      area += (f.vertices[i] - f.vertices[0]).cross(f.vertices[i + 1] - f.vertices[0]);
    }
    // |area|/2 is the polygon's area (convex, so the fan is exact whatever the winding).
    volume += area.norm() / 2.0 * f.normal.dot(f.vertices[0] - c) / 3.0;
  }
  return std::max(volume, 0.0);
}

}  // namespace

void validate_box(const OrientedBox& box, const char* what) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(box.size[i]) || box.size[i] <= 0.0 || box.size[i] > kMaxBoxExtent) {
      throw std::invalid_argument(describe(what, box) + ": size must be in (0, 1e6] m, got (" +
                                  std::to_string(box.size.x()) + ", " +
                                  std::to_string(box.size.y()) + ", " +
                                  std::to_string(box.size.z()) + ")");
    }
  }
  if (!box.pose.position.allFinite() || box.pose.position.cwiseAbs().maxCoeff() > kMaxBoxExtent) {
    throw std::invalid_argument(describe(what, box) + ": position must be finite, within 1e6 m");
  }
  const double norm = box.pose.orientation.coeffs().norm();
  if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-5) {
    throw std::invalid_argument(describe(what, box) +
                                ": orientation must be a unit quaternion, norm is " +
                                std::to_string(norm));
  }
}

double intersection_volume(const OrientedBox& a, const OrientedBox& b) {
  validate_box(a, "intersection_volume: box a");
  validate_box(b, "intersection_volume: box b");
  // Separated bounding spheres: nothing to clip.
  const double reach = (a.size.norm() + b.size.norm()) / 2.0;
  if ((a.pose.position - b.pose.position).norm() >= reach) return 0.0;

  const double scale = std::max(a.size.maxCoeff(), b.size.maxCoeff()) +
                       std::max(a.pose.position.cwiseAbs().maxCoeff(),
                                b.pose.position.cwiseAbs().maxCoeff());
  const double eps = 1e-12 * std::max(scale, 1.0);
  std::vector<Face> faces = box_faces(a);
  const Eigen::Matrix3d Rb = b.pose.orientation.normalized().toRotationMatrix();
  for (int k = 0; k < 3; ++k) {
    for (double s : {-1.0, 1.0}) {
      const Vec n = s * Rb.col(k);
      const double d = n.dot(b.pose.position) + b.size[k] / 2.0;
      if (!clip(faces, n, d, eps)) return 0.0;
    }
  }
  return std::min(polyhedron_volume(faces), std::min(a.volume(), b.volume()));
}

double volumetric_difference(const OrientedBox& desired, const OrientedBox& placed) {
  const double overlap = intersection_volume(desired, placed);
  return std::max(desired.volume() - overlap, 0.0);
}

double volumetric_threshold(const Eigen::Vector3d& tile_size) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(tile_size[i]) || tile_size[i] <= 0.0 || tile_size[i] > kMaxBoxExtent) {
      throw std::invalid_argument("volumetric_threshold: tile_size must be in (0, 1e6] m");
    }
  }
  return tile_size.maxCoeff() * tile_size.minCoeff() * 0.005;
}

}  // namespace gco
