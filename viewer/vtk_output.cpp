// VTK writers for patches.vtp, sensor sets and PNG images (see vtk_output.h).
#include "viewer/vtk_output.h"

#include <vtkAlgorithm.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDoubleArray.h>
#include <vtkExecutive.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStructuredGrid.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLStructuredGridWriter.h>

#include <cstring>
#include <stdexcept>

#include "core/output_file.h"
#include "core/photometry.h"

namespace radsim {

namespace {

// Keeps the errors a writer reports, so that VTK does not print its multi-line
// diagnostics; we throw one message of our own instead.
class ErrorCollector : public vtkCommand {
  public:
    static ErrorCollector* New() { return new ErrorCollector; }
    void Execute(vtkObject*, unsigned long, void* data) override {
        if (message.empty() && data) message = static_cast<const char*>(data);
    }
    std::string message;
};

// Runs `write()`, a writer's Write() into memory; throws std::runtime_error
// naming `what` when VTK reports an error.
template <class WriteFn>
void run_writer(const char* what, vtkAlgorithm* writer, WriteFn write) {
    vtkNew<ErrorCollector> errors;
    writer->AddObserver(vtkCommand::ErrorEvent, errors);
    writer->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, errors);  // "returned failure"
    const bool ok = write();
    if (!ok || writer->GetErrorCode() != 0 || !errors->message.empty())
        throw std::runtime_error(std::string(what) + ": the VTK writer failed");
}

// The XML file's bytes, built in memory: VTK never touches the disk, so a
// full disk is seen by our own writes (core/output_file.h), errno and all.
template <class Writer>
std::string xml_data(const char* what, Writer* writer, vtkDataObject* data) {
    writer->SetInputData(data);
    writer->SetDataModeToBinary();
    writer->SetCompressorTypeToZLib();
    writer->SetHeaderTypeToUInt64();  // no 4 GiB limit on a compressed array
    writer->WriteToOutputStringOn();
    run_writer(what, writer, [&] { return writer->Write() == 1; });
    return writer->GetOutputString();
}

vtkSmartPointer<vtkDoubleArray> new_array(const char* name, int components, vtkIdType n) {
    auto a = vtkSmartPointer<vtkDoubleArray>::New();
    a->SetName(name);
    a->SetNumberOfComponents(components);
    a->SetNumberOfTuples(n);
    return a;
}

void check_size(const std::vector<Rgb>& values, size_t n, const char* name, const char* caller) {
    if (!values.empty() && values.size() != n)
        throw std::invalid_argument(std::string(caller) + ": '" + name + "' has " +
                                    std::to_string(values.size()) + " values for " +
                                    std::to_string(n) + " elements");
}

// A 3-component array from per-element colours; zeros when `values` is empty.
vtkSmartPointer<vtkDoubleArray> rgb_array(const char* name, const std::vector<Rgb>& values,
                                          size_t n, const char* caller) {
    check_size(values, n, name, caller);
    auto a = new_array(name, 3, vtkIdType(n));
    for (size_t i = 0; i < n; ++i) {
        const Rgb c = values.empty() ? Rgb() : values[i];
        a->SetTuple3(vtkIdType(i), c.r, c.g, c.b);
    }
    return a;
}

// Illuminance in lux, 179·Y(E) (interface.md, "Units"); zeros when `e` is empty.
vtkSmartPointer<vtkDoubleArray> lux_array(const std::vector<Rgb>& e, size_t n, const char* caller) {
    check_size(e, n, "irradiance", caller);
    auto a = new_array("lux", 1, vtkIdType(n));
    for (size_t i = 0; i < n; ++i)
        a->SetValue(vtkIdType(i), e.empty() ? 0.0 : to_photometric(e[i]));
    return a;
}

}  // namespace

std::string patches_vtp_data(const PatchMesh& m, const std::vector<Rgb>& radiosity,
                             const std::vector<Rgb>& irradiance) {
    const char* caller = "write_patches_vtp";
    const size_t n = m.size();
    const size_t nv = m.positions.size();
    if (m.tri.size() != 3 * n)
        throw std::invalid_argument("write_patches_vtp: tri has " + std::to_string(m.tri.size()) +
                                    " indices for " + std::to_string(n) + " patches");
    for (uint32_t v : m.tri)
        if (v >= nv) throw std::invalid_argument("write_patches_vtp: vertex index out of range");

    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(vtkIdType(nv));
    for (size_t v = 0; v < nv; ++v) {
        const Vec3& p = m.positions[v];
        points->SetPoint(vtkIdType(v), p.x, p.y, p.z);
    }
    vtkNew<vtkCellArray> triangles;
    triangles->AllocateExact(vtkIdType(n), vtkIdType(3 * n));
    for (size_t i = 0; i < n; ++i) {
        const vtkIdType ids[3] = {m.tri[3 * i], m.tri[3 * i + 1], m.tri[3 * i + 2]};
        triangles->InsertNextCell(3, ids);
    }
    vtkNew<vtkPolyData> poly;
    poly->SetPoints(points);
    poly->SetPolys(triangles);

    vtkCellData* cd = poly->GetCellData();
    cd->AddArray(rgb_array("radiosity", radiosity, n, caller));
    cd->AddArray(rgb_array("irradiance", irradiance, n, caller));
    cd->AddArray(lux_array(irradiance, n, caller));
    cd->AddArray(rgb_array("reflectance", m.reflectance, n, caller));
    cd->AddArray(rgb_array("emission", m.exitance, n, caller));
    auto area = new_array("area", 1, vtkIdType(n));
    for (size_t i = 0; i < n; ++i) area->SetValue(vtkIdType(i), m.area[i]);
    cd->AddArray(area);
    cd->SetActiveScalars("lux");

    // Vertex radiosity: sum(A_i B_i) / sum(A_i) over the patches i around the
    // vertex. Scattering over the patches visits exactly the (vertex, patch)
    // pairs of the vertex_patches CSR, and needs no adjacency to be built.
    std::vector<Rgb> weighted(nv);
    std::vector<double> weight(nv, 0.0);
    if (!radiosity.empty()) {
        for (size_t i = 0; i < n; ++i)
            for (int k = 0; k < 3; ++k) {
                const uint32_t v = m.tri[3 * i + k];
                weighted[v] += radiosity[i] * m.area[i];
                weight[v] += m.area[i];
            }
    }
    auto point_b = new_array("radiosity", 3, vtkIdType(nv));
    for (size_t v = 0; v < nv; ++v) {
        const Rgb b = weight[v] > 0 ? weighted[v] / weight[v] : Rgb();
        point_b->SetTuple3(vtkIdType(v), b.r, b.g, b.b);
    }
    poly->GetPointData()->AddArray(point_b);

    vtkNew<vtkXMLPolyDataWriter> writer;
    return xml_data("patches.vtp", writer.Get(), poly);
}

void write_patches_vtp(const std::string& path, const PatchMesh& m,
                       const std::vector<Rgb>& radiosity, const std::vector<Rgb>& irradiance) {
    write_file_atomic(path, patches_vtp_data(m, radiosity, irradiance));
}

std::string sensor_file_extension(const SensorSet& s) { return s.nu > 0 ? ".vts" : ".vtp"; }

std::string sensors_vtk_data(const SensorSet& s, const std::vector<Rgb>& irradiance) {
    const char* caller = "write_sensors_vtk";
    const size_t n = s.points.size();
    const bool grid = s.nu > 0;
    if (grid && (s.nv <= 0 || size_t(s.nu) * size_t(s.nv) != n))
        throw std::invalid_argument("write_sensors_vtk: grid '" + s.name + "' is " +
                                    std::to_string(s.nu) + " x " + std::to_string(s.nv) +
                                    " but has " + std::to_string(n) + " points");

    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(vtkIdType(n));
    for (size_t i = 0; i < n; ++i) {
        const Vec3& p = s.points[i].position;
        points->SetPoint(vtkIdType(i), p.x, p.y, p.z);
    }
    auto lux = lux_array(irradiance, n, caller);
    auto e = rgb_array("irradiance", irradiance, n, caller);

    if (grid) {
        // Structured point order is i fastest, then j: VTK's id j·nu + i is the
        // sensor index of interface.md ("sensors", grid).
        vtkNew<vtkStructuredGrid> sg;
        sg->SetDimensions(s.nu, s.nv, 1);
        sg->SetPoints(points);
        sg->GetPointData()->AddArray(lux);
        sg->GetPointData()->AddArray(e);
        sg->GetPointData()->SetActiveScalars("lux");
        vtkNew<vtkXMLStructuredGridWriter> writer;
        return xml_data("sensor grid", writer.Get(), sg);
    }

    vtkNew<vtkCellArray> verts;
    verts->AllocateExact(vtkIdType(n), vtkIdType(n));
    for (size_t i = 0; i < n; ++i) {
        const vtkIdType id = vtkIdType(i);
        verts->InsertNextCell(1, &id);
    }
    auto normal = new_array("normal", 3, vtkIdType(n));
    for (size_t i = 0; i < n; ++i) {
        const Vec3& d = s.points[i].normal;
        normal->SetTuple3(vtkIdType(i), d.x, d.y, d.z);
    }
    vtkNew<vtkPolyData> cloud;
    cloud->SetPoints(points);
    cloud->SetVerts(verts);
    cloud->GetPointData()->AddArray(lux);
    cloud->GetPointData()->AddArray(e);
    cloud->GetPointData()->SetNormals(normal);
    cloud->GetPointData()->SetActiveScalars("lux");
    vtkNew<vtkXMLPolyDataWriter> writer;
    return xml_data("sensor points", writer.Get(), cloud);
}

void write_sensors_vtk(const std::string& path, const SensorSet& s,
                       const std::vector<Rgb>& irradiance) {
    write_file_atomic(path, sensors_vtk_data(s, irradiance));
}

std::string png_data(int w, int h, const std::vector<uint8_t>& rgb8) {
    if (w <= 0 || h <= 0 || rgb8.size() != size_t(w) * size_t(h) * 3)
        throw std::invalid_argument("write_png: " + std::to_string(rgb8.size()) + " bytes for a " +
                                    std::to_string(w) + " x " + std::to_string(h) + " RGB image");
    vtkNew<vtkImageData> image;
    image->SetDimensions(w, h, 1);
    image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
    auto* dst = static_cast<uint8_t*>(image->GetScalarPointer());
    const size_t row = size_t(w) * 3;
    for (int y = 0; y < h; ++y)  // VTK images are bottom-up: our row 0 is VTK's row h-1
        std::memcpy(dst + size_t(h - 1 - y) * row, rgb8.data() + size_t(y) * row, row);

    vtkNew<vtkPNGWriter> writer;
    writer->SetInputData(image);
    writer->WriteToMemoryOn();
    run_writer("PNG", writer.Get(), [&] {
        writer->Write();
        return writer->GetResult() !=
               nullptr;  // vtkImageWriter::Write reports failure through the error code
    });
    vtkUnsignedCharArray* bytes = writer->GetResult();
    return std::string(reinterpret_cast<const char*>(bytes->GetPointer(0)),
                       size_t(bytes->GetNumberOfTuples()) * size_t(bytes->GetNumberOfComponents()));
}

void write_png(const std::string& path, int w, int h, const std::vector<uint8_t>& rgb8) {
    write_file_atomic(path, png_data(w, h, rgb8));
}

}  // namespace radsim
