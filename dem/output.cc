// DEM output writers (see output.h).
#include "dem/output.h"

#include "common/curve_rows.h"

#include "common/files.h"
#include "dem/structure.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace softcrystal
{
  namespace
  {
    const CurveRows &dem_rows()
    {
      static const CurveRows rows("dem stress_strain.csv", {{"time_s", "%.9g"},
                                                            {"strain", "%.9g"},
                                                            {"stress_kPa", "%.9g"},
                                                            {"stress_micro_kPa", "%.9g"},
                                                            {"kinetic_J", "%.9g"},
                                                            {"elastic_J", "%.9g"},
                                                            {"dissipated_J", "%.9g"},
                                                            {"work_J", "%.9g"},
                                                            {"pair_fraction", "%.6g"},
                                                            {"dt_s", "%.6g"},
                                                            {"zeta_small_mean", "%.6g"},
                                                            {"zeta_large_mean", "%.6g"},
                                                            {"phase", "%s"}});
      return rows;
    }
  } // namespace

  std::string dem_row_header() { return dem_rows().header(); }

  std::string dem_row_line(const DemRow &r)
  {
    return dem_rows().row({r.time_s, r.strain, r.stress_kPa, r.stress_micro_kPa, r.kinetic_J,
                           r.elastic_J, r.dissipated_J, r.work_J, r.pair_fraction, r.dt_s,
                           r.zeta_small_mean, r.zeta_large_mean,
                           std::string(r.loading ? "loading" : "unloading")});
  }

  SnapshotData snapshot_of(const Particles &p, const Domain &walls,
                           const std::array<std::string, 2> &material)
  {
    SnapshotData s;
    s.x        = p.x;
    s.y        = p.y;
    s.radius   = p.radius;
    s.vx       = p.vx;
    s.vy       = p.vy;
    s.fx       = p.fx;
    s.fy       = p.fy;
    s.species  = p.species;
    s.material = material;
    s.domain   = walls;
    for (std::size_t i = 0; i < s.x.size(); ++i)
      walls.periodic.wrap(s.x[i], s.y[i]);
    return s;
  }

  std::string snapshot_csv(const SnapshotData &s)
  {
    std::ostringstream out;
    out << "id,x_mm,y_mm,radius_mm,material\n";
    char line[256];
    for (std::size_t i = 0; i < s.x.size(); ++i)
      {
        std::snprintf(line, sizeof line, "%zu,%.12g,%.12g,%.12g,%s\n", i, s.x[i], s.y[i],
                      s.radius[i], s.material[s.species[i]].c_str());
        out << line;
      }
    return out.str();
  }

  std::string snapshot_vtu(const SnapshotData &s)
  {
    const std::size_t  n = s.x.size();
    std::ostringstream out;
    out.precision(12);
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\">\n"
        << "<UnstructuredGrid><Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n
        << "\">\n<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << s.x[i] << ' ' << s.y[i] << " 0\n";
    out << "</DataArray></Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
           "format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << i << '\n';
    out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << i + 1 << '\n';
    out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << "1\n";
    out << "</DataArray>\n</Cells>\n<PointData Scalars=\"radius\">\n"
        << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << s.radius[i] << '\n';
    out << "</DataArray>\n<DataArray type=\"Int32\" Name=\"material\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << s.species[i] << '\n';
    out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" "
           "format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << s.vx[i] << ' ' << s.vy[i] << " 0\n";
    out << "</DataArray>\n<DataArray type=\"Float64\" Name=\"force\" NumberOfComponents=\"3\" "
           "format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      out << s.fx[i] << ' ' << s.fy[i] << " 0\n";
    out << "</DataArray>\n</PointData>\n</Piece></UnstructuredGrid>\n</VTKFile>\n";
    return out.str();
  }

  namespace
  {
    void append_png_bytes(png_structp png, png_bytep data, png_size_t length)
    {
      auto *out = static_cast<std::string *>(png_get_io_ptr(png));
      out->append(reinterpret_cast<const char *>(data), length);
    }
    void flush_png(png_structp) {}

    /// RGB rows to PNG bytes (libpng; its error path is a longjmp, kept
    /// in this small function so that no caller state can be clobbered).
    std::string encode_png(const std::vector<unsigned char> &image, const int width,
                           const int height)
    {
      std::string bytes;
      png_structp png  = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
      png_infop   info = png ? png_create_info_struct(png) : nullptr;
      if (!png || !info)
        throw NumericalError("PNG encoder could not start");
      if (setjmp(png_jmpbuf(png)))
        {
          png_destroy_write_struct(&png, &info);
          throw NumericalError("PNG encoding failed");
        }
      png_set_write_fn(png, &bytes, append_png_bytes, flush_png);
      png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                   PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
      png_write_info(png, info);
      for (int row = 0; row < height; ++row)
        png_write_row(png,
                      const_cast<png_bytep>(&image[static_cast<std::size_t>(row) * width * 3]));
      png_write_end(png, nullptr);
      png_destroy_write_struct(&png, &info);
      return bytes;
    }
  } // namespace

  std::string snapshot_png(const SnapshotData &s, const int pixels)
  {
    const auto box  = s.domain.extent();
    double     xmin = box[0], xmax = box[1], ymin = box[2], ymax = box[3];
    for (std::size_t i = 0; i < s.x.size(); ++i)
      {
        xmin = std::min(xmin, s.x[i] - s.radius[i]);
        xmax = std::max(xmax, s.x[i] + s.radius[i]);
        ymin = std::min(ymin, s.y[i] - s.radius[i]);
        ymax = std::max(ymax, s.y[i] + s.radius[i]);
      }
    const double margin = 0.02 * std::max(xmax - xmin, ymax - ymin);
    xmin -= margin;
    xmax += margin;
    ymin -= margin;
    ymax += margin;
    const double               scale  = pixels / std::max(xmax - xmin, ymax - ymin);
    const int                  width  = std::max(1, static_cast<int>((xmax - xmin) * scale));
    const int                  height = std::max(1, static_cast<int>((ymax - ymin) * scale));
    std::vector<unsigned char> image(static_cast<std::size_t>(width) * height * 3, 255);
    const auto                 put = [&](int px, int py, const unsigned char rgb[3]) {
      if (px < 0 || py < 0 || px >= width || py >= height)
        return;
      unsigned char *c = &image[(static_cast<std::size_t>(py) * width + px) * 3];
      c[0]             = rgb[0];
      c[1]             = rgb[1];
      c[2]             = rgb[2];
    };
    // Walls in black.
    const unsigned char black[3] = {0, 0, 0};
    const auto          to_px    = [&](double x) { return static_cast<int>((x - xmin) * scale); };
    const auto to_py = [&](double y) { return height - 1 - static_cast<int>((y - ymin) * scale); };
    for (const Wall &w : s.domain.walls)
      for (int t = -1; t <= 1; ++t)
        {
          if (w.nx != 0)
            for (int py = 0; py < height; ++py)
              put(to_px(w.px) + t, py, black);
          if (w.ny != 0)
            for (int px = 0; px < width; ++px)
              put(px, to_py(w.py) + t, black);
        }
    // Disks: large (species 0) grey-blue, small (species 1) orange.
    const unsigned char fill[2][3] = {{110, 150, 200}, {230, 120, 40}};
    const unsigned char edge[3]    = {40, 40, 40};
    for (std::size_t i = 0; i < s.x.size(); ++i)
      {
        const double r  = s.radius[i] * scale;
        const double cx = (s.x[i] - xmin) * scale, cy = height - 1 - (s.y[i] - ymin) * scale;
        for (int py = static_cast<int>(cy - r) - 1; py <= static_cast<int>(cy + r) + 1; ++py)
          for (int px = static_cast<int>(cx - r) - 1; px <= static_cast<int>(cx + r) + 1; ++px)
            {
              const double d = std::hypot(px + 0.5 - cx, py + 0.5 - cy);
              if (d <= r - 1.0)
                put(px, py, fill[s.species[i]]);
              else if (d <= r)
                put(px, py, edge);
            }
      }
    return encode_png(image, width, height);
  }

  void write_snapshot(const std::filesystem::path &folder, const std::string &label,
                      const SnapshotData &snapshot, const bool pictures)
  {
    const auto dir = folder / "snapshots";
    write_file_atomically(dir / (label + ".csv"), snapshot_csv(snapshot));
    if (pictures)
      {
        write_file_atomically(dir / (label + ".vtu"), snapshot_vtu(snapshot));
        write_file_atomically(dir / (label + ".png"), snapshot_png(snapshot));
      }
  }

  void write_snapshot_collection(const std::filesystem::path    &folder,
                                 const std::vector<std::string> &labels)
  {
    std::ostringstream out;
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
    for (std::size_t i = 0; i < labels.size(); ++i)
      out << "  <DataSet timestep=\"" << i << "\" file=\"" << labels[i] << ".vtu\"/>\n";
    out << "</Collection>\n</VTKFile>\n";
    write_file_atomically(folder / "snapshots" / "snapshots.pvd", out.str());
  }
} // namespace softcrystal
