// Output files: VTK frames read back with VTK's own reader, the .pvd
// collection, gauges.csv, and field-name validation.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataReader.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "mpe/error.hpp"
#include "mpe/output.hpp"

namespace fs = std::filesystem;

namespace {

// A fresh directory under the system temp dir, removed afterwards.
struct TempDir {
  fs::path path;
  TempDir() {
    static std::atomic<int> counter{0};
    path = fs::temp_directory_path() /
           ("mpe_test_output_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const fs::path& f) {
  std::ifstream in(f);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// One particle of each kind plus a second fluid one, every value distinct.
mpe::Particles sample_particles(double shift) {
  mpe::Particles p;
  const mpe::Kind kinds[] = {mpe::Kind::fluid, mpe::Kind::wall, mpe::Kind::dummy, mpe::Kind::msd,
                             mpe::Kind::fluid};
  for (int i = 0; i < 5; ++i) {
    p.add({0.1 * i + shift, 0.01 * i - 0.02}, kinds[i]);
    p.velocity[i] = {0.5 * i - 1.0, -0.25 * i + shift};
    p.pressure[i] = 100.0 * i + 0.125 + shift;
    p.number_density[i] = 2.24141 - 0.01 * i;
    p.free_surface[i] = (i % 2 == 0) ? 1 : 0;
  }
  return p;
}

vtkSmartPointer<vtkPolyData> read_vtp(const fs::path& f) {
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(f.c_str());
  reader->Update();
  vtkSmartPointer<vtkPolyData> out = reader->GetOutput();
  return out;
}

void check_frame(const fs::path& file, const mpe::Particles& p, const std::vector<std::uint8_t>& frozen = {}) {
  REQUIRE(fs::exists(file));
  auto poly = read_vtp(file);
  REQUIRE(poly);
  const vtkIdType n = static_cast<vtkIdType>(p.size());
  REQUIRE(poly->GetNumberOfPoints() == n);
  // One vertex cell per point.
  REQUIRE(poly->GetNumberOfVerts() == n);
  REQUIRE(poly->GetVerts()->GetNumberOfConnectivityIds() == n);
  for (vtkIdType i = 0; i < n; ++i) {
    double r[3];
    poly->GetPoint(i, r);
    CHECK(r[0] == p.position[i].x());
    CHECK(r[1] == p.position[i].y());
    CHECK(r[2] == 0.0);
  }
  vtkPointData* pd = poly->GetPointData();
  auto* velocity = vtkDoubleArray::SafeDownCast(pd->GetArray("velocity"));
  auto* pressure = vtkDoubleArray::SafeDownCast(pd->GetArray("pressure"));
  auto* density = vtkDoubleArray::SafeDownCast(pd->GetArray("number_density"));
  auto* kind = vtkUnsignedCharArray::SafeDownCast(pd->GetArray("kind"));
  auto* surface = vtkUnsignedCharArray::SafeDownCast(pd->GetArray("free_surface"));
  REQUIRE(velocity);
  REQUIRE(pressure);
  REQUIRE(density);
  REQUIRE(kind);
  REQUIRE(surface);
  REQUIRE(velocity->GetNumberOfComponents() == 3);
  REQUIRE(velocity->GetNumberOfTuples() == n);
  REQUIRE(pressure->GetNumberOfTuples() == n);
  REQUIRE(density->GetNumberOfTuples() == n);
  REQUIRE(kind->GetNumberOfTuples() == n);
  REQUIRE(surface->GetNumberOfTuples() == n);
  for (vtkIdType i = 0; i < n; ++i) {
    CHECK(velocity->GetComponent(i, 0) == p.velocity[i].x());
    CHECK(velocity->GetComponent(i, 1) == p.velocity[i].y());
    CHECK(velocity->GetComponent(i, 2) == 0.0);
    CHECK(pressure->GetValue(i) == p.pressure[i]);
    CHECK(density->GetValue(i) == p.number_density[i]);
    CHECK(kind->GetValue(i) == (!frozen.empty() && frozen[i] ? 4 : static_cast<unsigned char>(p.kind[i])));
    CHECK(surface->GetValue(i) == p.free_surface[i]);
  }
  // The kind codes carry their names: kind_names[code].
  auto* names = vtkStringArray::SafeDownCast(poly->GetFieldData()->GetAbstractArray("kind_names"));
  REQUIRE(names);
  REQUIRE(names->GetNumberOfValues() == 5);
  CHECK(names->GetValue(0) == "fluid");
  CHECK(names->GetValue(1) == "wall");
  CHECK(names->GetValue(2) == "dummy");
  CHECK(names->GetValue(3) == "msd");
  CHECK(names->GetValue(4) == "frozen");
}

}  // namespace

TEST_CASE("output lists the known fields", "[output]") {
  const std::vector<std::string> expected{"velocity", "pressure", "number_density", "kind",
                                          "free_surface"};
  CHECK(mpe::output_fields() == expected);
}

TEST_CASE("output VTK frames read back with every point and array", "[output]") {
  TempDir tmp;
  const fs::path dir = tmp.path / "nested" / "run";  // created on demand
  const mpe::Particles a = sample_particles(0.0), b = sample_particles(0.5);
  mpe::VtkSeries series(dir, mpe::output_fields());
  CHECK(series.frames() == 0);
  series.write(a, 0.0);
  CHECK(series.frames() == 1);
  // Water the economy froze: its own kind code, whatever kind it acts as.
  std::vector<std::uint8_t> frozen(b.size(), 0);
  frozen[1] = frozen[2] = 1;  // acting as a wall and a dummy
  series.write(b, 0.05, frozen);
  CHECK(series.frames() == 2);

  check_frame(dir / "particles_000000.vtp", a);
  check_frame(dir / "particles_000001.vtp", b, frozen);

  // Appended raw binary, zlib-compressed.
  const std::string head = slurp(dir / "particles_000000.vtp");
  CHECK(head.find("<AppendedData encoding=\"raw\">") != std::string::npos);
  CHECK(head.find("compressor=\"vtkZLibDataCompressor\"") != std::string::npos);
}

TEST_CASE("output collection lists the frames with their times", "[output]") {
  TempDir tmp;
  mpe::VtkSeries series(tmp.path, {"pressure"});
  const double times[] = {0.0, 0.05, 0.1, 1.25};
  for (double t : times) series.write(sample_particles(t), t);

  const fs::path pvd = tmp.path / "particles.pvd";
  REQUIRE(fs::exists(pvd));
  CHECK_FALSE(fs::exists(tmp.path / "particles.pvd.tmp"));
  const std::string xml = slurp(pvd);
  CHECK(xml.find("<VTKFile type=\"Collection\"") != std::string::npos);
  CHECK(xml.find("</VTKFile>") != std::string::npos);

  const std::regex dataset(
      "<DataSet timestep=\"([^\"]*)\" group=\"\" part=\"0\" file=\"([^\"]*)\"/>");
  std::vector<double> listed_times;
  std::vector<std::string> listed_files;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), dataset);
       it != std::sregex_iterator(); ++it) {
    listed_times.push_back(std::stod((*it)[1]));
    listed_files.push_back((*it)[2]);
  }
  REQUIRE(listed_times.size() == 4);
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK(listed_times[i] == Approx(times[i]).margin(1e-12));
    char name[32];
    std::snprintf(name, sizeof name, "particles_%06zu.vtp", i);
    CHECK(listed_files[i] == name);
    CHECK(fs::exists(tmp.path / listed_files[i]));
  }

  // Only the requested field is written.
  auto poly = read_vtp(tmp.path / "particles_000003.vtp");
  CHECK(poly->GetPointData()->GetArray("pressure") != nullptr);
  CHECK(poly->GetPointData()->GetArray("velocity") == nullptr);
  CHECK(poly->GetPointData()->GetArray("kind") == nullptr);
  CHECK(poly->GetNumberOfPoints() == 5);
}

TEST_CASE("output gauge table has an empty cell for a missing reading", "[output]") {
  TempDir tmp;
  fs::create_directories(tmp.path);
  const fs::path csv = tmp.path / "gauges.csv";
  {
    mpe::GaugeTable table(csv, {"g1", "g2"});
    table.add(0.0, {0.1, std::nullopt});
    table.add(0.5, {std::nullopt, -0.002});
    // Flushed on every row: readable while the table is still open.
    const auto now = lines_of(csv);
    REQUIRE(now.size() == 3);
    table.add(1.0 / 3.0, {1.0 / 3.0, std::nullopt});
    CHECK_THROWS(table.add(2.0, {1.0}));  // one value per gauge
  }
  const auto lines = lines_of(csv);
  REQUIRE(lines.size() == 4);
  CHECK(lines[0] == "t,g1,g2");
  CHECK(lines[1] == "0,0.1,");
  CHECK(lines[2] == "0.5,,-0.002");
  CHECK(lines[3] == "0.333333333,0.333333333,");
}

TEST_CASE("output rejects an unknown field name", "[output]") {
  TempDir tmp;
  const fs::path dir = tmp.path / "never";
  try {
    mpe::VtkSeries series(dir, {"velocity", "vorticity"});
    FAIL("no CaseError for an unknown field");
  } catch (const mpe::CaseError& e) {
    const std::string what = e.what();
    CHECK(what.find("vorticity") != std::string::npos);
    for (const auto& f : mpe::output_fields()) CHECK(what.find(f) != std::string::npos);
  }
  CHECK_THROWS_AS(mpe::VtkSeries(dir, {"Pressure"}), mpe::CaseError);
  // Nothing is written for a bad case.
  CHECK_FALSE(fs::exists(dir));
}
