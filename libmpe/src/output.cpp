#include "mpe/output.hpp"

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "mpe/error.hpp"

namespace fs = std::filesystem;

namespace mpe {

const std::vector<std::string>& output_fields() {
  static const std::vector<std::string> known{"velocity", "pressure", "number_density", "kind",
                                              "free_surface"};
  return known;
}

namespace {

constexpr unsigned char kFrozenCode = 4;  // after Kind's codes: fluid, wall, dummy, msd

std::string known_list() {
  std::string s;
  for (const auto& f : output_fields()) s += (s.empty() ? "" : ", ") + f;
  return s;
}

std::string frame_name(std::size_t frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "particles_%06zu.vtp", frame);
  return buf;
}

// The time printed in a file (%.12g or %.9g) read back as the same step's:
// within a relative 1e-9.
bool at_or_before(double t, double limit) { return t <= limit + 1e-9 * std::max(1.0, std::abs(limit)); }

}  // namespace

void write_atomically(const fs::path& file, const std::string& text) {
  fs::path tmp = file;
  tmp += ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw RunError("cannot write '" + tmp.string() + "'");
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) throw RunError("cannot write '" + tmp.string() + "'");
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) throw RunError("cannot rename '" + tmp.string() + "' to '" + file.string() + "': " +
                         ec.message());
}

VtkSeries::VtkSeries(fs::path dir, std::vector<std::string> fields, std::optional<double> resume_at)
    : dir_(std::move(dir)) {
  // Validate before touching the disk: a bad case writes nothing.
  for (const auto& f : fields) {
    const auto& known = output_fields();
    if (std::find(known.begin(), known.end(), f) == known.end())
      throw CaseError("unknown output field '" + f + "' (known: " + known_list() + ")");
    if (std::find(fields_.begin(), fields_.end(), f) == fields_.end()) fields_.push_back(f);
  }
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw RunError("cannot create output directory '" + dir_.string() + "': " + ec.message());
  if (!resume_at) return;
  std::ifstream in(dir_ / "particles.pvd");
  std::stringstream text;
  text << in.rdbuf();
  const std::string xml = text.str();
  static const std::regex entry(R"re(<DataSet timestep="([^"]*)"[^>]*file="([^"]*)")re");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), entry); it != std::sregex_iterator(); ++it) {
    const double t = std::strtod((*it)[1].str().c_str(), nullptr);
    // Frames are numbered in order: a later number would be written again.
    if (!at_or_before(t, *resume_at) || (*it)[2].str() != frame_name(times_.size())) break;
    times_.push_back(t);
    files_.push_back((*it)[2].str());
  }
  write_collection();  // the later frames no longer listed
}

void VtkSeries::write(const Particles& p, double time, std::span<const std::uint8_t> frozen) {
  const vtkIdType n = static_cast<vtkIdType>(p.size());

  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(n);
  for (vtkIdType i = 0; i < n; ++i)
    points->SetPoint(i, p.position[i].x(), p.position[i].y(), 0.0);

  // One vertex cell per point: without cells ParaView draws nothing.
  vtkNew<vtkIdTypeArray> connectivity;
  connectivity->SetNumberOfValues(n);
  for (vtkIdType i = 0; i < n; ++i) connectivity->SetValue(i, i);
  vtkNew<vtkCellArray> verts;
  verts->SetData(1, connectivity);

  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetVerts(verts);

  // ParaView reads TimeValue from field data when a frame is opened alone.
  vtkNew<vtkDoubleArray> time_value;
  time_value->SetName("TimeValue");
  time_value->InsertNextValue(time);
  poly->GetFieldData()->AddArray(time_value);

  vtkPointData* pd = poly->GetPointData();
  for (const auto& f : fields_) {
    if (f == "velocity") {
      vtkNew<vtkDoubleArray> a;
      a->SetName("velocity");
      a->SetNumberOfComponents(3);
      a->SetNumberOfTuples(n);
      for (vtkIdType i = 0; i < n; ++i) {
        const double v[3] = {p.velocity[i].x(), p.velocity[i].y(), 0.0};
        a->SetTypedTuple(i, v);
      }
      pd->AddArray(a);
    } else if (f == "pressure" || f == "number_density") {
      const std::vector<double>& src = f == "pressure" ? p.pressure : p.number_density;
      vtkNew<vtkDoubleArray> a;
      a->SetName(f.c_str());
      a->SetNumberOfValues(n);
      for (vtkIdType i = 0; i < n; ++i) a->SetValue(i, src[i]);
      pd->AddArray(a);
    } else if (f == "kind") {
      vtkNew<vtkUnsignedCharArray> a;
      a->SetName("kind");
      a->SetNumberOfValues(n);
      const bool flagged = frozen.size() == p.size();
      for (vtkIdType i = 0; i < n; ++i)
        a->SetValue(i, flagged && frozen[i] ? kFrozenCode : static_cast<unsigned char>(p.kind[i]));
      pd->AddArray(a);
      // The code -> name table travels with the data: kind_names[code].
      vtkNew<vtkStringArray> names;
      names->SetName("kind_names");
      for (Kind k : {Kind::fluid, Kind::wall, Kind::dummy, Kind::msd})
        names->InsertNextValue(kind_name(k));
      names->InsertNextValue("frozen");
      poly->GetFieldData()->AddArray(names);
    } else {  // free_surface
      vtkNew<vtkUnsignedCharArray> a;
      a->SetName("free_surface");
      a->SetNumberOfValues(n);
      for (vtkIdType i = 0; i < n; ++i) a->SetValue(i, p.free_surface[i]);
      pd->AddArray(a);
    }
  }

  const std::string name = frame_name(times_.size());
  const fs::path file = dir_ / name;
  // Written aside and renamed: a frame file is whole or absent, whenever
  // the run is killed.
  fs::path tmp = file;
  tmp += ".tmp";
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName(tmp.c_str());
  writer->SetInputData(poly);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();  // raw binary: a third smaller than base64
  writer->SetCompressorTypeToZLib();
  writer->SetHeaderTypeToUInt64();  // large frames overflow 32-bit block sizes
  if (writer->Write() != 1) throw RunError("cannot write VTK frame '" + file.string() + "'");
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) throw RunError("cannot rename '" + tmp.string() + "' to '" + file.string() + "': " + ec.message());

  // Only a complete frame enters the collection.
  times_.push_back(time);
  files_.push_back(name);
  write_collection();
}

void VtkSeries::write_collection() const {
  std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  char buf[64];
  for (std::size_t i = 0; i < times_.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.12g", times_[i]);
    // Relative file names keep the output directory relocatable.
    xml += "    <DataSet timestep=\"" + std::string(buf) + "\" group=\"\" part=\"0\" file=\"" +
           files_[i] + "\"/>\n";
  }
  xml += "  </Collection>\n</VTKFile>\n";
  write_atomically(dir_ / "particles.pvd", xml);
}

// ---------------------------------------------------------------------------

struct GaugeTable::Impl {
  std::FILE* file = nullptr;
  std::size_t columns = 0;
  std::string path;
};

namespace {
// CSV cell text for a gauge name: quoted only when it has to be.
std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}
}  // namespace

GaugeTable::GaugeTable(const fs::path& file, const std::vector<std::string>& names,
                       std::optional<double> resume_at)
    : impl_(new Impl) {
  impl_->columns = names.size();
  impl_->path = file.string();
  std::string header = "t";
  for (const auto& n : names) {
    header += ',';  // (separate appends dodge a GCC 12 -Wrestrict false positive)
    header += csv_cell(n);
  }
  std::string kept = header + "\n";
  if (resume_at) {
    std::ifstream in(file);
    std::string line;
    if (!std::getline(in, line) || line != header) {
      delete impl_;
      throw CaseError("gauge table '" + file.string() + "' has the gauges '" + line +
                      "', the case '" + header + "': resume with the gauges the run was started with");
    }
    while (std::getline(in, line) && at_or_before(std::strtod(line.c_str(), nullptr), *resume_at))
      kept += line + "\n";
  }
  try {
    write_atomically(file, kept);
  } catch (...) {
    delete impl_;
    throw;
  }
  impl_->file = std::fopen(file.c_str(), "a");
  if (!impl_->file) {
    delete impl_;
    throw RunError("cannot write gauge table '" + file.string() + "'");
  }
}

GaugeTable::~GaugeTable() {
  if (impl_->file) std::fclose(impl_->file);
  delete impl_;
}

void GaugeTable::add(double t, const std::vector<std::optional<double>>& values) {
  if (values.size() != impl_->columns)
    throw std::invalid_argument("gauge table '" + impl_->path + "': " +
                                std::to_string(values.size()) + " values for " +
                                std::to_string(impl_->columns) + " gauges");
  std::FILE* f = impl_->file;
  std::fprintf(f, "%.9g", t);
  for (const auto& v : values) {
    // Empty cell = no valid reading; a non-finite value is no reading either.
    if (v && std::isfinite(*v))
      std::fprintf(f, ",%.9g", *v);
    else
      std::fputc(',', f);
  }
  std::fputc('\n', f);
  // Flushed per row so an interrupted run keeps every sample taken.
  if (std::fflush(f) != 0 || std::ferror(f))
    throw RunError("cannot write gauge table '" + impl_->path + "'");
}

}  // namespace mpe
