#pragma once
// Checkpoints for tests: a small one with an entry of every kind, and copying one entry by
// entry, for tests that need one the library would never write (a NaN parameter, a negative
// counter, a missing record) and for the fuzzer's oracle (what a reader loaded, written back,
// must be the input again).
#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "lirf/core/error.hpp"
#include "lirf/core/types.hpp"
#include "lirf/io/checkpoint.hpp"

// One entry of every kind: f32 and f64 matrices, a scalar, an integer, a string.
inline lirf::CheckpointWriter small_checkpoint() {
  lirf::CheckpointWriter w;
  w.put("w", lirf::Mat<2, 3>::Constant(1.5f));
  w.put("b", Eigen::VectorXd::LinSpaced(3, -1.0, 1.0));
  w.put_scalar("lr", 3e-4);
  w.put_int("step", 12345);
  w.put_string("env", "pendulum");
  return w;
}

// Writes every entry of `r` into `w` in the order it was written, in its own kind and dtype,
// except those for which edit(name, w) returns true: edit has then written what it wants in
// their place, or nothing.
template <class Edit>
void copy_checkpoint(const lirf::CheckpointReader& r, lirf::CheckpointWriter& w, Edit&& edit) {
  for (const std::string& name : r.names()) {
    if (edit(name, w)) continue;
    // The reader names no kinds: each getter refuses the kinds it does not read.
    bool matrix = true;
    try {
      r.shape(name);
    } catch (const lirf::Error&) {
      matrix = false;
    }
    if (matrix) {
      try {
        w.put(name, r.get<Eigen::MatrixXf>(name));
      } catch (const lirf::Error&) {
        w.put(name, r.get<Eigen::MatrixXd>(name));
      }
      continue;
    }
    try {
      w.put_scalar(name, r.get_scalar(name));
      continue;
    } catch (const lirf::Error&) {
    }
    try {
      w.put_int(name, r.get_int(name));
      continue;
    } catch (const lirf::Error&) {
    }
    w.put_string(name, r.get_string(name));
  }
}

// The checkpoint at `path` rewritten in place with edit (see copy_checkpoint).
template <class Edit>
void edit_checkpoint(const std::filesystem::path& path, Edit&& edit) {
  lirf::CheckpointWriter w;
  {
    const lirf::CheckpointReader r(path);
    copy_checkpoint(r, w, edit);
  }
  w.write(path);
}
