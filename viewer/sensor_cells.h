// Sensor files as the viewer shows them (inside viewer/ only: VTK types).
// `radsim solve` writes a grid sensor set as a structured grid
// (sensors_<set>.vts) and a point set as vertices (sensors_<set>.vtp), both
// with point data (lux, irradiance); the viewer colours cells. Each sensor
// point becomes a small rectangle around it carrying its values as cell data,
// cell k for sensor k: a grid's cells tile it (the spacing between its points
// along u and v), a point's face its normal.
#pragma once
#include <vtkSmartPointer.h>

#include <string>

class vtkPolyData;
class vtkStructuredGrid;

namespace radsim {

// The cells of a grid's points; null, with the reason in `why`, for an empty grid.
vtkSmartPointer<vtkPolyData> grid_sensor_cells(vtkStructuredGrid* grid, std::string& why);

// The cells of a point set (vertices only; the point array "normal" gives
// each square's facing, +z without it): squares of side about half the
// spacing the points would have spread evenly over their bounding box.
vtkSmartPointer<vtkPolyData> point_sensor_cells(vtkPolyData* points, std::string& why);

}  // namespace radsim
