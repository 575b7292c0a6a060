// A small multilayer perceptron in float32 with flat parameter storage (the Q-network).
//
// Math. sizes = {n_0, n_1, ..., n_L}: n_0 inputs, L layers, n_L outputs. Layer l (0-based) maps
// a_l (n_l x B) to z_{l+1} = W_l a_l + b_l, with W_l of shape n_{l+1} x n_l and b_l of length
// n_{l+1}; a_{l+1} = ReLU(z_{l+1}) for hidden layers and a_L = z_L (linear) for the output.
// Batches hold one sample per column.
//
// Storage. All parameters live in one contiguous float buffer owned by the Mlp, in layer order,
// each layer as W_l (column-major) followed by b_l. weight(l) and bias(l) are Eigen::Map views
// into that buffer, so an optimiser, a target-network copy or a model file sees one flat span.
//
// Work memory. Activations and back-propagated errors live in an MlpWorkspace that the caller
// allocates once for a maximum batch size; Forward and Backward then allocate nothing.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "runtime/core/rng.h"

namespace firefleet::learning {

using MatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;
using VectorXf = Eigen::Matrix<float, Eigen::Dynamic, 1>;

class MlpWorkspace;

class Mlp {
 public:
  // sizes = {inputs, hidden..., outputs}; at least two entries, all >= 1. Parameters are zero
  // until Initialize() or a copy into params().
  explicit Mlp(std::vector<int> sizes);

  // {n_0, ..., n_L}.
  const std::vector<int>& sizes() const { return sizes_; }
  // L, the number of affine layers (hidden layers + 1).
  int num_layers() const { return static_cast<int>(sizes_.size()) - 1; }
  int input_size() const { return sizes_.front(); }
  int output_size() const { return sizes_.back(); }
  // Total number of floats in the parameter buffer.
  std::int64_t num_params() const { return static_cast<std::int64_t>(params_.size()); }
  // Multiply-adds of one forward pass of one sample (weights only).
  std::int64_t MultiplyAddsPerSample() const;

  // The flat parameter buffer (num_params() floats), layout described above.
  std::span<float> params() { return {params_.data(), static_cast<size_t>(params_.size())}; }
  std::span<const float> params() const {
    return {params_.data(), static_cast<size_t>(params_.size())};
  }
  // Offset of W_l in the flat buffer; b_l follows W_l.
  std::int64_t weight_offset(int l) const { return offsets_[l]; }
  std::int64_t bias_offset(int l) const {
    return offsets_[l] + static_cast<std::int64_t>(sizes_[l + 1]) * sizes_[l];
  }

  // W_l, n_{l+1} x n_l, a view into params().
  Eigen::Map<MatrixXf> weight(int l);
  Eigen::Map<const MatrixXf> weight(int l) const;
  // b_l, n_{l+1}, a view into params().
  Eigen::Map<VectorXf> bias(int l);
  Eigen::Map<const VectorXf> bias(int l) const;

  // He-uniform initialisation: W_l ~ U(-sqrt(6 / n_l), +sqrt(6 / n_l)), b_l = 0, drawn from
  // `rng` in layer order (deterministic for a seed).
  void Initialize(core::Rng& rng);

  // Forward pass of the first `batch` columns of ws.input(); the result is ws.output(batch)
  // (n_L x batch). batch <= ws.capacity(). Does not allocate.
  void Forward(int batch, MlpWorkspace& ws) const;

  // Back-propagation after Forward(batch, ws) on the same workspace. The caller writes
  // dLoss/dOutput (n_L x batch) into ws.output_grad(batch); this overwrites `grad`
  // (num_params() floats, same layout as params()) with dLoss/dParams. Does not allocate.
  void Backward(int batch, MlpWorkspace& ws, std::span<float> grad) const;

 private:
  std::vector<int> sizes_;
  std::vector<std::int64_t> offsets_;
  VectorXf params_;
};

// Per-caller scratch memory of an Mlp: activations of every layer and their errors, for up to
// capacity() samples. Not shared between threads.
class MlpWorkspace {
 public:
  // Allocates room for `capacity` samples of `net`'s shape.
  MlpWorkspace(const Mlp& net, int capacity);

  int capacity() const { return capacity_; }
  // Grows to at least `capacity` samples (allocates only when it must grow).
  void Reserve(int capacity);

  // Input block, n_0 x batch; fill it before Forward().
  auto input(int batch) { return act_[0].leftCols(batch); }
  // Output block of the last Forward(), n_L x batch.
  auto output(int batch) const { return act_.back().leftCols(batch); }
  // dLoss/dOutput block, n_L x batch; fill it before Backward().
  auto output_grad(int batch) { return delta_.back().leftCols(batch); }

 private:
  friend class Mlp;
  std::vector<int> sizes_;
  int capacity_ = 0;
  std::vector<MatrixXf> act_;    // act_[l]: a_l, n_l x capacity (act_[0] = input)
  std::vector<MatrixXf> delta_;  // delta_[l]: dLoss/dz_l, n_l x capacity (delta_[0] unused)
};

}  // namespace firefleet::learning
