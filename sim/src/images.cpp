#include "pitlab/sim/images.hpp"

#include <exiv2/exiv2.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fmt/format.h>
#include <fstream>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/rng.hpp"

namespace pitlab::sim {
namespace fs = std::filesystem;

EffectSettings parse_effects(const ConfigNode& n) {
  EffectSettings e;
  e.distortion = n.get("distortion", e.distortion);
  e.exposure_s = n.get("exposure_s", e.exposure_s, Range::closed(0.0, 1.0));
  e.readout_s = n.get("readout_s", e.readout_s, Range::closed(0.0, 1.0));
  e.vignetting = n.get("vignetting", e.vignetting, Range::closed(0.0, 1.0));
  e.gain_sigma = n.get("gain_sigma", e.gain_sigma, Range::closed(0.0, 0.5));
  e.noise_sigma = n.get("noise_sigma", e.noise_sigma, Range::closed(0.0, 100.0));
  e.jpeg_quality = n.get("jpeg_quality", e.jpeg_quality, Range::closed(10, 100));
  if (auto c = n.child("cloud_shadows")) e.cloud_shadows = parse_cloud_shadows(*c);
  e.sun_motion = n.get("sun_motion", e.sun_motion);
  n.finish();
  return e;
}

namespace {
// `img` resampled (bilinear, edges replicated) so that output pixel (x, y) shows the input at
// source_of(x, y).
template <class SourceOf>
cv::Mat resampled(const cv::Mat& img, SourceOf source_of) {
  cv::Mat map_x(img.rows, img.cols, CV_32F), map_y(img.rows, img.cols, CV_32F);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Point2f p = source_of(x, y);
      map_x.at<float>(y, x) = p.x;
      map_y.at<float>(y, x) = p.y;
    }
  cv::Mat out;
  cv::remap(img, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}
}  // namespace

cv::Mat apply_effects(const cv::Mat& ideal, const Camera& cam, const EffectOptions& o, std::uint64_t seed) {
  cv::Mat img = ideal.clone();
  if (!o.illumination.empty()) {
    cv::Mat f, field;
    img.convertTo(f, CV_32FC(img.channels()));
    cv::Mat planes[] = {o.illumination, o.illumination, o.illumination, o.illumination};
    cv::merge(planes, static_cast<std::size_t>(img.channels()), field);
    cv::multiply(f, field, f);
    f.convertTo(img, img.type());
  }
  if (o.distortion && !cam.distortion.is_zero()) {
    // Output pixel p (distorted) shows what the ideal pinhole image has at undistort(p).
    img = resampled(img, [&](int x, int y) {
      const Eigen::Vector2d xd((x - cam.cx_px) / cam.fx_px, (y - cam.cy_px) / cam.fy_px);
      const auto xu = cam.undistort(xd);
      return xu ? cv::Point2f(static_cast<float>(cam.fx_px * xu->x() + cam.cx_px), static_cast<float>(cam.fy_px * xu->y() + cam.cy_px))
                : cv::Point2f(-1.f, -1.f);
    });
  }
  if (o.rolling_shutter_px != 0.0) {
    // Output row y shows the ground the middle row's camera sees at row y - s (y / H - 1/2).
    img = resampled(img, [&](int x, int y) {
      return cv::Point2f(static_cast<float>(x), static_cast<float>(y - o.rolling_shutter_px * (y / static_cast<double>(img.rows) - 0.5)));
    });
  }
  if (o.motion_blur_px >= 1.0) {
    const int k = static_cast<int>(std::round(o.motion_blur_px)) | 1;  // odd, centred
    cv::blur(img, img, cv::Size(1, k));
  }
  if (o.vignetting > 0 || o.noise_sigma > 0 || o.gain != 1.0) {
    cv::Mat f;
    img.convertTo(f, CV_32FC(img.channels()));
    if (o.vignetting > 0) {
      const double half_diag2 = (cam.width_px * cam.width_px + cam.height_px * cam.height_px) / 4.0;
      for (int y = 0; y < f.rows; ++y) {
        float* row = f.ptr<float>(y);
        for (int x = 0; x < f.cols; ++x) {
          const double r2 = ((x - cam.cx_px) * (x - cam.cx_px) + (y - cam.cy_px) * (y - cam.cy_px)) / half_diag2;
          for (int c = 0; c < f.channels(); ++c) row[x * f.channels() + c] *= static_cast<float>(1.0 - o.vignetting * r2);
        }
      }
    }
    if (o.gain != 1.0) f *= o.gain;
    if (o.noise_sigma > 0) {
      Rng rng(seed);
      std::normal_distribution<float> n(0.f, static_cast<float>(o.noise_sigma));
      for (int y = 0; y < f.rows; ++y) {
        float* row = f.ptr<float>(y);
        for (int i = 0; i < f.cols * f.channels(); ++i) row[i] += n(rng);
      }
    }
    f.convertTo(img, img.type());  // saturating
  }
  return img;
}

namespace {
// Degrees as the EXIF triple of rationals: degrees, minutes, seconds (1e-4 s resolution).
std::string dms(double deg) {
  deg = std::abs(deg);
  const int d = static_cast<int>(deg);
  const int m = static_cast<int>((deg - d) * 60);
  const long s = std::lround(((deg - d) * 60 - m) * 60 * 10000);
  return fmt::format("{}/1 {}/1 {}/10000", d, m, s);
}
}  // namespace

void write_jpeg(const fs::path& path, const cv::Mat& image, const ExifInfo& e, int quality) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, quality}))
    throw Error(fmt::format("{}: could not encode JPEG", path.string()));
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!f) throw Error(fmt::format("{}: could not write", path.string()));
  }
  try {
    auto img = Exiv2::ImageFactory::open(out.temp_path().string());
    Exiv2::ExifData d;
    d["Exif.Image.Make"] = e.make;
    d["Exif.Image.Model"] = e.model;
    d["Exif.Image.DateTime"] = e.datetime;
    d["Exif.Photo.DateTimeOriginal"] = e.datetime;
    d["Exif.Photo.FocalLength"] = Exiv2::Rational(static_cast<int>(std::lround(e.focal_mm * 1000)), 1000);
    d["Exif.Photo.PixelXDimension"] = static_cast<uint32_t>(image.cols);
    d["Exif.Photo.PixelYDimension"] = static_cast<uint32_t>(image.rows);
    auto version = Exiv2::Value::create(Exiv2::unsignedByte);
    version->read("2 3 0 0");
    d.add(Exiv2::ExifKey("Exif.GPSInfo.GPSVersionID"), version.get());
    d["Exif.GPSInfo.GPSLatitudeRef"] = e.gps.lat_deg >= 0 ? "N" : "S";
    Exiv2::URationalValue lat, lon;
    lat.read(dms(e.gps.lat_deg));
    lon.read(dms(e.gps.lon_deg));
    d.add(Exiv2::ExifKey("Exif.GPSInfo.GPSLatitude"), &lat);
    d["Exif.GPSInfo.GPSLongitudeRef"] = e.gps.lon_deg >= 0 ? "E" : "W";
    d.add(Exiv2::ExifKey("Exif.GPSInfo.GPSLongitude"), &lon);
    auto alt_ref = Exiv2::Value::create(Exiv2::unsignedByte);
    alt_ref->read(e.gps.h_m >= 0 ? "0" : "1");
    d.add(Exiv2::ExifKey("Exif.GPSInfo.GPSAltitudeRef"), alt_ref.get());
    d["Exif.GPSInfo.GPSAltitude"] = Exiv2::URational(static_cast<uint32_t>(std::lround(std::abs(e.gps.h_m) * 1000)), 1000);
    img->setExifData(d);
    img->writeMetadata();
  } catch (const Exiv2::Error& err) {
    throw Error(fmt::format("{}: could not write EXIF: {}", path.string(), err.what()));
  }
  out.commit();
}

}  // namespace pitlab::sim
