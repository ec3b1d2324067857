#include "kt_cosserat_sim/dataset_hdf5.hpp"

#include <H5Cpp.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

namespace kt_cosserat_sim {
namespace cli {
namespace {

void writeString(H5::H5Object& object, const char* name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  H5::Attribute attribute = object.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  attribute.write(type, value);
}

void writeDouble(H5::H5Object& object, const char* name, double value) {
  H5::Attribute attribute = object.createAttribute(name, H5::PredType::IEEE_F64LE, H5::DataSpace(H5S_SCALAR));
  attribute.write(H5::PredType::NATIVE_DOUBLE, &value);
}

void writeInt(H5::H5Object& object, const char* name, long long value) {
  H5::Attribute attribute = object.createAttribute(name, H5::PredType::STD_I64LE, H5::DataSpace(H5S_SCALAR));
  attribute.write(H5::PredType::NATIVE_LLONG, &value);
}

void writeUnsigned(H5::H5Object& object, const char* name, unsigned long long value) {
  H5::Attribute attribute = object.createAttribute(name, H5::PredType::STD_U64LE, H5::DataSpace(H5S_SCALAR));
  attribute.write(H5::PredType::NATIVE_ULLONG, &value);
}

void writeVector(H5::H5Object& object, const char* name, const Eigen::Vector3d& value) {
  const hsize_t dims[1] = {3};
  H5::Attribute attribute = object.createAttribute(name, H5::PredType::IEEE_F64LE, H5::DataSpace(1, dims));
  attribute.write(H5::PredType::NATIVE_DOUBLE, value.data());
}

template <typename T>
void writeArray(H5::H5File& file, const char* name, const std::vector<T>& data, std::vector<hsize_t> dims,
                const H5::PredType& file_type, const H5::PredType& memory_type, const char* units,
                const std::string& description) {
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DataSet set = file.createDataSet(name, file_type, space);
  set.write(data.data(), memory_type);
  writeString(set, "units", units);
  writeString(set, "description", description);
}

// The limb file as a scalar dataset of one fixed-length UTF-8 string. The reader reads datasets only: libhdf5 1.10
// decodes attribute messages without bounds checks (a damaged one made H5Aexists read past the object header) and
// follows a variable-length string's global heap id unchecked (a damaged file crashed or hung in H5HG_read).
void writeText(H5::H5File& file, const char* name, const std::string& text, const std::string& description) {
  H5::StrType type(H5::PredType::C_S1, std::max<std::size_t>(text.size(), 1));
  type.setCset(H5T_CSET_UTF8);
  type.setStrpad(H5T_STR_NULLPAD);
  H5::DataSet set = file.createDataSet(name, type, H5::DataSpace(H5S_SCALAR));
  set.write(text, type);
  writeString(set, "units", "text");
  writeString(set, "description", description);
}

// Reading. Everything libhdf5 is asked to copy is checked first against what the writer writes: each dataset's
// type, extent and storage (a declared extent without storage reads as fill values, and a filter can expand a few
// bytes into gigabytes). No attribute is read.

std::string typeName(H5T_class_t type_class, std::size_t size) {
  const char* name = type_class == H5T_INTEGER ? "integer" : type_class == H5T_FLOAT ? "float" : "string";
  return std::to_string(size) + "-byte " + name;
}

// `name` opened with its type of `type_class` and `size` bytes, its storage in the file, unfiltered, as kt_dataset
// writes it: `values` elements (counted by the caller from the extent) of `size` bytes.
H5::DataSet openChecked(H5::H5File& file, const std::string& path, const char* name, H5T_class_t type_class,
                        std::size_t size) {
  if (!file.nameExists(name)) throw std::runtime_error(path + ": no /" + name);
  H5::DataSet set = file.openDataSet(name);
  const H5::DataType type = set.getDataType();
  if (type.getClass() != type_class || type.getSize() != size || type.isVariableStr()) {
    throw std::runtime_error(path + ": /" + name + " is not of " + typeName(type_class, size) + " values");
  }
  return set;
}

void checkStorage(const H5::DataSet& set, const std::string& path, const char* name, hsize_t values, std::size_t size,
                  std::uint64_t file_size) {
  const H5::DSetCreatPropList layout = set.getCreatePlist();
  const H5D_layout_t kind = layout.getLayout();
  const hsize_t bytes = values * size;
  if (layout.getNfilters() != 0 || (kind != H5D_CONTIGUOUS && kind != H5D_COMPACT) || set.getStorageSize() != bytes ||
      bytes > file_size) {
    throw std::runtime_error(path + ": /" + name + " does not store its " + std::to_string(values) +
                             " values in the file as kt_dataset writes them (" + std::to_string(set.getStorageSize()) +
                             " bytes stored, in a file of " + std::to_string(file_size) + ")");
  }
}

template <typename T>
std::vector<T> readArray(H5::H5File& file, const std::string& path, const char* name, const H5::PredType& memory_type,
                         H5T_class_t type_class, std::uint64_t file_size, std::vector<hsize_t>& dims) {
  H5::DataSet set = openChecked(file, path, name, type_class, sizeof(T));
  H5::DataSpace space = set.getSpace();
  const int rank = space.getSimpleExtentType() == H5S_SIMPLE ? space.getSimpleExtentNdims() : 0;
  if (rank < 1 || rank > 3) throw std::runtime_error(path + ": /" + name + " has rank " + std::to_string(rank));
  dims.assign(static_cast<std::size_t>(rank), 0);
  space.getSimpleExtentDims(dims.data());
  // A crafted file can declare any extent in a few bytes: bound the allocation by what kt_dataset can write
  // (kMaxDatasetSteps steps of at most 4 values) before making it.
  constexpr hsize_t kMaxValues = static_cast<hsize_t>(kMaxDatasetSteps) * kTendonCount;
  hsize_t count = 1;
  for (hsize_t d : dims) {
    if (d != 0 && count > kMaxValues / d) {
      throw std::runtime_error(path + ": /" + name + " declares more than " + std::to_string(kMaxValues) +
                               " values (kt_dataset writes at most " + std::to_string(kMaxDatasetSteps) + " steps)");
    }
    count *= d;
  }
  checkStorage(set, path, name, count, sizeof(T), file_size);
  std::vector<T> data(count);
  set.read(data.data(), memory_type);
  return data;
}

// /limb_yaml, which must be a limb file (a crafted or damaged one is refused here, not later in kt_train or the node
// that would read it from the weights file).
std::string readLimbYaml(H5::H5File& file, const std::string& path, std::uint64_t file_size) {
  if (!file.nameExists("limb_yaml")) {
    throw std::runtime_error(path +
                             ": no /limb_yaml: a dataset of format 3 or older, whose limb is an attribute, "
                             "which this reader does not read (write it again with kt_dataset)");
  }
  H5::DataSet set = file.openDataSet("limb_yaml");
  const H5::DataType type = set.getDataType();
  const std::size_t size = type.getSize();
  if (type.getClass() != H5T_STRING || type.isVariableStr() || size > kMaxLimbYamlBytes) {
    throw std::runtime_error(path + ": /limb_yaml is not a fixed-length string of at most " +
                             std::to_string(kMaxLimbYamlBytes) + " bytes");
  }
  if (set.getSpace().getSimpleExtentType() != H5S_SCALAR) throw std::runtime_error(path + ": /limb_yaml is not scalar");
  checkStorage(set, path, "limb_yaml", 1, size, file_size);
  const H5::StrType file_type = set.getStrType();
  H5::StrType memory_type(H5::PredType::C_S1, size);
  memory_type.setCset(file_type.getCset());
  memory_type.setStrpad(file_type.getStrpad());
  std::string text(size, '\0');
  set.read(text.data(), memory_type);
  text.resize(std::min(text.find('\0'), text.size()));
  try {
    parseLimbYaml(text, path + ": /limb_yaml");
  } catch (const LimbFileError& e) {
    throw std::runtime_error(e.what());
  }
  return text;
}

}  // namespace

std::string encodeDatasetHdf5(const Dataset& dataset, const DatasetConfig& config) {
  try {
    H5::Exception::dontPrint();
    // The core driver without a backing store: the file is built in memory and handed over as bytes, so that every
    // failure of the disk is reported by writeOutputBytes and none can leave libhdf5 with a half-closed file.
    H5::FileAccPropList access;
    access.setCore(1 << 20, false);
    H5::H5File file("kt_dataset (in memory)", H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, access);
    const hsize_t E = static_cast<hsize_t>(dataset.episodes);
    const hsize_t S = static_cast<hsize_t>(dataset.steps);
    writeArray(file, "tensions", dataset.tensions, {E, S, 4}, H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE,
               "N", "tendon tensions T1 T2 T3 T4 of each step; step 0 is the rest state (all zero)");
    writeArray(file, "tip_position", dataset.tip_position, {E, S, 3}, H5::PredType::IEEE_F64LE,
               H5::PredType::NATIVE_DOUBLE, "m",
               "tip position x y z in limb_base (backbone end p(L)); NaN where the solver returned no shape");
    writeArray(file, "converged", dataset.converged, {E, S}, H5::PredType::STD_U8LE, H5::PredType::NATIVE_UINT8, "1",
               "1 if the solver converged for this step, 0 if not");
    writeArray(file, "iterations", dataset.iterations, {E, S}, H5::PredType::STD_I32LE, H5::PredType::NATIVE_INT32, "1",
               "solver iterations of this step");
    writeArray(file, "residual", dataset.residual, {E, S}, H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE, "N m",
               "largest equilibrium (moment) residual of a cut at the end of the solve");
    writeArray(file, "split", dataset.split, {E}, H5::PredType::STD_U8LE, H5::PredType::NATIVE_UINT8, "1",
               "per episode: 0 train, 1 test (80/20 by a shuffle seeded with the root attribute seed)");
    writeArray(file, "mode", dataset.mode, {E}, H5::PredType::STD_U8LE, H5::PredType::NATIVE_UINT8, "1",
               "per episode: its tension protocol, " + modeCodes());
    writeArray(file, "rest_tip", std::vector<double>(dataset.rest_tip.data(), dataset.rest_tip.data() + 3), {3},
               H5::PredType::IEEE_F64LE, H5::PredType::NATIVE_DOUBLE, "m",
               "the tip at zero tensions, x y z in limb_base (the reference of distance from rest)");
    const LimbFile limb = config.model.effectiveLimb();
    // The whole limb as a limb file (toLimbYaml): what kt_train copies into the weights file and `kt_forward --limb`
    // reads back, the root attributes being a summary of it for h5py users.
    writeText(file, "limb_yaml", toLimbYaml(limb),
              "the limb of the data as a limb file (kt_cosserat_sim/docs/limb_file.md): --limb with the model flags "
              "applied");

    H5::Group root = file.openGroup("/");
    const LimbModel& model = limb.model;
    writeString(root, "generator", "kt_dataset (kt_cosserat_sim)");
    writeInt(root, "format_version", kDatasetFormatVersion);
    writeInt(root, "episodes", dataset.episodes);
    writeInt(root, "steps", dataset.steps);
    writeUnsigned(root, "seed", config.seed);
    writeString(root, "mode", toString(config.mode));
    writeString(root, "mode_codes", modeCodes());
    const TrajectoryShape& shape = config.shape;
    writeDouble(root, "walk_step_min", shape.walk_step_min);
    writeDouble(root, "walk_step_max", shape.walk_step_max);
    writeInt(root, "ramp_steps_min", shape.ramp_steps_min);
    writeInt(root, "ramp_steps_max", shape.ramp_steps_max);
    writeInt(root, "dwell_steps_min", shape.dwell_steps_min);
    writeInt(root, "dwell_steps_max", shape.dwell_steps_max);
    writeDouble(root, "reversal_peak_min", shape.reversal_peak_min);
    writeDouble(root, "test_fraction", config.test_fraction);
    writeString(root, "solver", limb.solver_kind == SolverKind::kShooting ? "shooting" : "two-stage");
    writeInt(root, "nodes", limb.solver.nodes);
    writeString(root, "axial_law", model.axial_law == AxialLaw::kExtensible ? "extensible" : "inextensible");
    writeDouble(root, "max_tension", model.max_tension);
    writeDouble(root, "tendon_friction", model.tendon_friction);
    writeDouble(root, "length", model.geometry.length);
    writeDouble(root, "base_diameter", model.geometry.base_diameter);
    writeDouble(root, "tip_diameter", model.geometry.tip_diameter);
    writeDouble(root, "tendon_offset_base", model.geometry.tendon_offset_base);
    writeDouble(root, "tendon_offset_tip", model.geometry.tendon_offset_tip);
    writeDouble(root, "youngs_modulus", model.material.youngs_modulus);
    writeDouble(root, "poisson_ratio", model.material.poisson_ratio);
    writeDouble(root, "density", model.material.density);
    writeDouble(root, "fluid_density", model.environment.fluid_density);
    writeDouble(root, "gravity", model.environment.gravity);
    writeVector(root, "gravity_direction", model.environment.gravity_direction);
    writeString(root, "frame", "limb_base");
    writeString(root, "units",
                "SI: tensions N, positions and lengths m, densities kg/m^3, gravity m/s^2, modulus Pa, residual N m");
    root.close();
    file.flush(H5F_SCOPE_GLOBAL);
    const ssize_t size = H5Fget_file_image(file.getId(), nullptr, 0);
    if (size < 0) throw std::runtime_error("cannot encode the HDF5 file: H5Fget_file_image failed");
    std::string image(static_cast<std::size_t>(size), '\0');
    if (H5Fget_file_image(file.getId(), image.data(), image.size()) != size) {
      throw std::runtime_error("cannot encode the HDF5 file: H5Fget_file_image failed");
    }
    file.close();
    return image;
  } catch (const H5::Exception& e) {
    throw std::runtime_error("cannot encode the HDF5 file: " + e.getDetailMsg());
  }
}

void writeDatasetHdf5(const kt_common::OutputTarget& target, const Dataset& dataset, const DatasetConfig& config) {
  kt_common::writeOutputBytes(target, encodeDatasetHdf5(dataset, config));
}

Dataset readDatasetHdf5(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) throw std::runtime_error(path + ": not a regular file");
  const std::uint64_t file_size = std::filesystem::file_size(path, error);
  if (error) throw std::runtime_error(path + ": " + error.message());
  try {
    H5::Exception::dontPrint();
    H5::H5File file(path, H5F_ACC_RDONLY);
    Dataset dataset;
    // First: a file of format 3 or older is said to be one rather than refused for a missing array.
    dataset.limb_yaml = readLimbYaml(file, path, file_size);
    std::vector<hsize_t> dims;
    dataset.tensions =
        readArray<double>(file, path, "tensions", H5::PredType::NATIVE_DOUBLE, H5T_FLOAT, file_size, dims);
    if (dims.size() != 3 || dims[2] != 4) throw std::runtime_error(path + ": /tensions is not [episodes, steps, 4]");
    dataset.episodes = static_cast<int>(dims[0]);
    dataset.steps = static_cast<int>(dims[1]);
    auto expect = [&](const char* name, std::vector<hsize_t> expected) {
      if (dims != expected) throw std::runtime_error(path + ": /" + name + " has an unexpected shape");
    };
    const hsize_t E = dims[0], S = dims[1];
    dataset.tip_position =
        readArray<double>(file, path, "tip_position", H5::PredType::NATIVE_DOUBLE, H5T_FLOAT, file_size, dims);
    expect("tip_position", {E, S, 3});
    dataset.converged =
        readArray<std::uint8_t>(file, path, "converged", H5::PredType::NATIVE_UINT8, H5T_INTEGER, file_size, dims);
    expect("converged", {E, S});
    dataset.iterations =
        readArray<std::int32_t>(file, path, "iterations", H5::PredType::NATIVE_INT32, H5T_INTEGER, file_size, dims);
    expect("iterations", {E, S});
    dataset.residual =
        readArray<double>(file, path, "residual", H5::PredType::NATIVE_DOUBLE, H5T_FLOAT, file_size, dims);
    expect("residual", {E, S});
    dataset.split =
        readArray<std::uint8_t>(file, path, "split", H5::PredType::NATIVE_UINT8, H5T_INTEGER, file_size, dims);
    expect("split", {E});
    dataset.mode =
        readArray<std::uint8_t>(file, path, "mode", H5::PredType::NATIVE_UINT8, H5T_INTEGER, file_size, dims);
    expect("mode", {E});
    for (std::uint8_t code : dataset.mode) {
      if (code >= kEpisodeModeCount) {
        throw std::runtime_error(path + ": /mode holds " + std::to_string(code) + ", not one of " + modeCodes());
      }
    }
    const std::vector<double> rest =
        readArray<double>(file, path, "rest_tip", H5::PredType::NATIVE_DOUBLE, H5T_FLOAT, file_size, dims);
    expect("rest_tip", {3});
    dataset.rest_tip = Eigen::Vector3d(rest[0], rest[1], rest[2]);
    for (std::uint8_t c : dataset.converged) dataset.failure_count += c ? 0 : 1;
    return dataset;
  } catch (const H5::Exception& e) {
    throw std::runtime_error("cannot read " + path + ": " + e.getDetailMsg());
  }
}

}  // namespace cli
}  // namespace kt_cosserat_sim
