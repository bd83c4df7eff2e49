#include "viewer/sensor_cells.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStructuredGrid.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/vec.h"

namespace radsim {

namespace {

Vec3 point_of(vtkPoints* p, vtkIdType i) {
    double x[3];
    p->GetPoint(i, x);
    return {x[0], x[1], x[2]};
}

// A rectangle c ± u/2 ± v/2 per point, counter-clockwise about u × v, and
// the points' data arrays as cell data (sensor k is cell k).
vtkSmartPointer<vtkPolyData> rectangles(const std::vector<Vec3>& c, const std::vector<Vec3>& u,
                                        const std::vector<Vec3>& v, vtkPointData* pd) {
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    vtkNew<vtkCellArray> quads;
    for (size_t k = 0; k < c.size(); ++k) {
        const Vec3 h = u[k] * 0.5, w = v[k] * 0.5;
        vtkIdType ids[4];
        const Vec3 corner[4] = {c[k] - h - w, c[k] + h - w, c[k] + h + w, c[k] - h + w};
        for (int j = 0; j < 4; ++j)
            ids[j] = pts->InsertNextPoint(corner[j].x, corner[j].y, corner[j].z);
        quads->InsertNextCell(4, ids);
    }
    poly->SetPoints(pts);
    poly->SetPolys(quads);
    for (int a = 0; a < pd->GetNumberOfArrays(); ++a) {
        vtkDataArray* src = pd->GetArray(a);
        if (!src || !src->GetName() || src->GetNumberOfTuples() != vtkIdType(c.size())) continue;
        vtkSmartPointer<vtkDataArray> copy;
        copy.TakeReference(src->NewInstance());
        copy->DeepCopy(src);
        poly->GetCellData()->AddArray(copy);
    }
    return poly;
}

}  // namespace

vtkSmartPointer<vtkPolyData> grid_sensor_cells(vtkStructuredGrid* grid, std::string& why) {
    int dims[3];
    grid->GetDimensions(dims);
    const int nu = dims[0], nv = dims[1];
    vtkPoints* p = grid->GetPoints();
    if (!p || nu <= 0 || nv <= 0 || p->GetNumberOfPoints() != vtkIdType(nu) * nv) {
        why = "the sensor grid has no points";
        return nullptr;
    }
    auto at = [&](int i, int j) { return point_of(p, vtkIdType(j) * nu + i); };
    std::vector<Vec3> c, u, v;
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            // The spacing along each direction, from the neighbours on either side.
            const int i0 = std::max(0, i - 1), i1 = std::min(nu - 1, i + 1);
            const int j0 = std::max(0, j - 1), j1 = std::min(nv - 1, j + 1);
            Vec3 du = i1 > i0 ? (at(i1, j) - at(i0, j)) * (1.0 / (i1 - i0)) : Vec3{};
            Vec3 dv = j1 > j0 ? (at(i, j1) - at(i, j0)) * (1.0 / (j1 - j0)) : Vec3{};
            // A row or a column of points: squares across it; a single point: a unit square.
            if (length(du) == 0 && length(dv) == 0) du = {1, 0, 0}, dv = {0, 1, 0};
            const Vec3 side = std::fabs(normalize(length(du) > 0 ? du : dv).z) < 0.9
                                  ? Vec3{0, 0, 1}
                                  : Vec3{1, 0, 0};
            if (length(du) == 0) du = normalize(cross(dv, side)) * length(dv);
            if (length(dv) == 0) dv = normalize(cross(side, du)) * length(du);
            c.push_back(at(i, j));
            u.push_back(du);
            v.push_back(dv);
        }
    return rectangles(c, u, v, grid->GetPointData());
}

vtkSmartPointer<vtkPolyData> point_sensor_cells(vtkPolyData* points, std::string& why) {
    vtkPoints* p = points->GetPoints();
    const vtkIdType n = p ? p->GetNumberOfPoints() : 0;
    if (n == 0) {
        why = "the sensor set has no points";
        return nullptr;
    }
    double b[6];
    p->GetBounds(b);
    const double diag = std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) +
                                  (b[5] - b[4]) * (b[5] - b[4]));
    const double side = diag > 0 ? 0.5 * diag / std::sqrt(double(n)) : 1.0;
    vtkDataArray* normals = points->GetPointData()->GetArray("normal");
    if (normals && (normals->GetNumberOfComponents() != 3 || normals->GetNumberOfTuples() != n))
        normals = nullptr;
    std::vector<Vec3> c, u, v;
    for (vtkIdType k = 0; k < n; ++k) {
        Vec3 nk{0, 0, 1};
        if (normals) {
            double d[3];
            normals->GetTuple(k, d);
            const Vec3 m{d[0], d[1], d[2]};
            if (length(m) > 0 && std::isfinite(length(m))) nk = normalize(m);
        }
        Vec3 t, s;
        orthonormal_basis(nk, t, s);
        s = cross(nk, t);  // t x s = nk: the square's front faces the sensor's normal
        c.push_back(point_of(p, k));
        u.push_back(t * side);
        v.push_back(s * side);
    }
    return rectangles(c, u, v, points->GetPointData());
}

}  // namespace radsim
