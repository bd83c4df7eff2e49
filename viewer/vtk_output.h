// Writers for the VTK files of interface.md ("What `solve` writes"): the patch
// mesh as XML PolyData, sensor sets as a structured grid or a point cloud, and
// PNG images. VTK stays inside vtk_output.cpp; this header needs only the core.
//
// VTK builds each file in memory (the *_data functions); the bytes go to disk
// through core/output_file.h, so a file appears whole or not at all, and a full
// disk is an error of ours, not VTK's. The write_* functions write one file
// through write_file_atomic; failures throw std::runtime_error("<path>: cannot
// write ..."); inconsistent array sizes throw std::invalid_argument.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/patches.h"
#include "core/scene.h"
#include "core/vec.h"

namespace radsim {

// patches.vtp: one triangle per patch (cell i = patch i), binary, zlib-compressed.
// Cell data: radiosity (3, W/m²), irradiance (3, W/m²), lux (1, 179·Y of
// irradiance), reflectance (3), emission (3, exitance W/m²), area (1, m²).
// Point data: radiosity (3), the area-weighted average over the patches around
// each vertex. Empty `radiosity` / `irradiance` (a meshing-only run) write zeros.
std::string patches_vtp_data(const PatchMesh& m, const std::vector<Rgb>& radiosity,
                             const std::vector<Rgb>& irradiance);
void write_patches_vtp(const std::string& path, const PatchMesh& m,
                       const std::vector<Rgb>& radiosity, const std::vector<Rgb>& irradiance);

// ".vts" for a grid set (nu > 0), ".vtp" for a list of points.
std::string sensor_file_extension(const SensorSet& s);

// A grid set as a vtkStructuredGrid (nu × nv points, index j·nu + i); a point
// set as a point cloud of vertex cells. Point data: lux (1), irradiance (3,
// W/m²), and for a point set also normal (3). `path` carries the extension of
// sensor_file_extension(s). Empty `irradiance` writes zeros.
std::string sensors_vtk_data(const SensorSet& s, const std::vector<Rgb>& irradiance);
void write_sensors_vtk(const std::string& path, const SensorSet& s,
                       const std::vector<Rgb>& irradiance);

// An 8-bit RGB image, w·h·3 bytes, row 0 at the top.
std::string png_data(int w, int h, const std::vector<uint8_t>& rgb8);
void write_png(const std::string& path, int w, int h, const std::vector<uint8_t>& rgb8);

}  // namespace radsim
