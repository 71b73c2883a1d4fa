#include "proj_crs.hpp"

#include <proj.h>
#include <proj_experimental.h>  // proj_crs_promote_to_3D (stable since PROJ 6.3, declared here)

#include <fmt/format.h>
#include <cmath>
#include <deque>
#include <map>
#include <stdexcept>

#include "pitlab/core/error.hpp"

namespace pitlab::detail {

namespace {
// One PROJ context for the program, and one lock for every PROJ call: a context per CRS would
// hold its own connection to proj.db (megabytes each), and PROJ objects are not thread-safe.
struct Proj {
  PJ_CONTEXT* ctx = proj_context_create();
  std::mutex mutex;
  Proj() { proj_log_level(ctx, PJ_LOG_NONE); }
  ~Proj() { proj_context_destroy(ctx); }
};
Proj& proj() {
  static Proj p;
  return p;
}
}  // namespace

struct ProjCrs::Handles {
  PJ* op = nullptr;  // the CRS (3D) -> EPSG:4978, axes normalised to GIS order
  ~Handles() {
    if (op) proj_destroy(op);
  }
};

ProjCrs::ProjCrs(int epsg) : h_(std::make_unique<Handles>()) {
  const std::lock_guard lock(proj().mutex);
  PJ_CONTEXT* ctx = proj().ctx;
  auto text = [](const char* s) { return std::string(s ? s : ""); };
  PJ* crs = proj_create(ctx, fmt::format("EPSG:{}", epsg).c_str());
  if (!crs) throw std::invalid_argument(fmt::format("EPSG:{} is not a CRS PROJ knows", epsg));
  const PJ_TYPE type = proj_get_type(crs);
  const bool two_d = type == PJ_TYPE_GEOGRAPHIC_2D_CRS || type == PJ_TYPE_PROJECTED_CRS;
  if (!(two_d || type == PJ_TYPE_GEOGRAPHIC_3D_CRS || type == PJ_TYPE_GEOCENTRIC_CRS)) {
    proj_destroy(crs);
    throw std::invalid_argument(fmt::format("EPSG:{} is not a geographic, geocentric or projected CRS (a vertical or compound CRS "
                                            "needs a geoid model; pitlab's heights are ellipsoidal)",
                                            epsg));
  }
  geographic_ = type == PJ_TYPE_GEOGRAPHIC_2D_CRS || type == PJ_TYPE_GEOGRAPHIC_3D_CRS;
  name_ = text(proj_get_name(crs));
  wkt_ = text(proj_as_wkt(ctx, crs, PJ_WKT1_GDAL, nullptr));
  // A 2D CRS promoted to 3D: the height is ellipsoidal on its own datum, so a datum change moves
  // it too (a 2D-to-3D pass-through would leave the height on the wrong ellipsoid).
  PJ* crs3d = two_d ? proj_crs_promote_to_3D(ctx, nullptr, crs) : crs;
  PJ* ecef = proj_create(ctx, "EPSG:4978");
  PJ* op = crs3d && ecef ? proj_create_crs_to_crs_from_pj(ctx, crs3d, ecef, nullptr, nullptr) : nullptr;
  if (op) {
    h_->op = proj_normalize_for_visualization(ctx, op);
    proj_destroy(op);
  }
  if (ecef) proj_destroy(ecef);
  if (crs3d != crs) proj_destroy(crs3d);
  proj_destroy(crs);
  if (!h_->op) throw std::invalid_argument(fmt::format("PROJ has no conversion from EPSG:{} to WGS84", epsg));
}

ProjCrs::~ProjCrs() {
  const std::lock_guard lock(proj().mutex);
  h_.reset();
}

void ProjCrs::note_operation() const {
  // PROJ picks among its candidate operations per point (by area of use and the grids at hand);
  // the one it used is what a record should name.
  if (PJ* used = proj_trans_get_last_used_operation(h_->op)) {
    const char* n = proj_get_name(used);
    if (n && operation_ != n) {
      operation_ = n;
      accuracy_m_ = proj_coordoperation_get_accuracy(proj().ctx, used);
    }
    proj_destroy(used);
  }
}

std::pair<std::string, double> ProjCrs::last_operation() const {
  const std::lock_guard lock(proj().mutex);
  return {operation_, accuracy_m_};
}

std::optional<Eigen::Vector3d> ProjCrs::transform(bool forward, const Eigen::Vector3d& p) const {
  const std::lock_guard lock(proj().mutex);
  const PJ_COORD out = proj_trans(h_->op, forward ? PJ_FWD : PJ_INV, proj_coord(p.x(), p.y(), p.z(), 0));
  note_operation();
  if (proj_errno(h_->op) != 0 || !std::isfinite(out.xyz.x)) {
    proj_errno_reset(h_->op);
    return std::nullopt;
  }
  return Eigen::Vector3d(out.xyz.x, out.xyz.y, out.xyz.z);
}

Eigen::Vector3d ProjCrs::to_ecef(const Eigen::Vector3d& p) const {
  if (const auto x = transform(true, p)) return *x;
  throw Error(fmt::format("{} ({}, {}, {}) has no WGS84 position (outside the CRS's domain)", name_, p.x(), p.y(), p.z()));
}

Eigen::Vector3d ProjCrs::from_ecef(const Eigen::Vector3d& x) const {
  if (const auto p = transform(false, x)) return *p;
  throw Error(fmt::format("ECEF ({}, {}, {}) has no coordinates in {} (outside its domain)", x.x(), x.y(), x.z(), name_));
}

std::shared_ptr<const ProjCrs> proj_crs(int epsg) {
  proj();  // constructed before the cache, so destroyed after the CRSs it holds
  static std::mutex mutex;
  static std::map<int, std::shared_ptr<const ProjCrs>> cache;
  static std::deque<int> order;  // oldest first: the cache holds at most kMaxCached codes
  constexpr std::size_t kMaxCached = 32;  // a transformation with its candidate operations is large
  const std::lock_guard lock(mutex);
  if (const auto it = cache.find(epsg); it != cache.end()) return it->second;
  auto crs = std::make_shared<const ProjCrs>(epsg);  // may throw: nothing is cached then
  if (cache.size() >= kMaxCached) {
    cache.erase(order.front());  // frames and converters still using it keep their copy
    order.pop_front();
  }
  cache.emplace(epsg, crs);
  order.push_back(epsg);
  return crs;
}

}  // namespace pitlab::detail
