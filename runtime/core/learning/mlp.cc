#include "runtime/core/learning/mlp.h"

#include <cmath>

#include "runtime/core/check.h"

namespace firefleet::learning {

Mlp::Mlp(std::vector<int> sizes) : sizes_(std::move(sizes)) {
  FIREFLEET_THROW_UNLESS(sizes_.size() >= 2, "an MLP needs at least an input and an output size, got ",
                         sizes_.size(), " sizes");
  std::int64_t total = 0;
  for (size_t l = 0; l < sizes_.size(); ++l) {
    FIREFLEET_THROW_UNLESS(sizes_[l] >= 1, "MLP layer ", l, " has size ", sizes_[l]);
    if (l + 1 < sizes_.size()) {
      offsets_.push_back(total);
      total += static_cast<std::int64_t>(sizes_[l + 1]) * (sizes_[l] + 1);
    }
  }
  params_ = VectorXf::Zero(total);
}

std::int64_t Mlp::MultiplyAddsPerSample() const {
  std::int64_t macs = 0;
  for (int l = 0; l < num_layers(); ++l) macs += static_cast<std::int64_t>(sizes_[l]) * sizes_[l + 1];
  return macs;
}

Eigen::Map<MatrixXf> Mlp::weight(int l) {
  return {params_.data() + offsets_[l], sizes_[l + 1], sizes_[l]};
}
Eigen::Map<const MatrixXf> Mlp::weight(int l) const {
  return {params_.data() + offsets_[l], sizes_[l + 1], sizes_[l]};
}
Eigen::Map<VectorXf> Mlp::bias(int l) { return {params_.data() + bias_offset(l), sizes_[l + 1]}; }
Eigen::Map<const VectorXf> Mlp::bias(int l) const {
  return {params_.data() + bias_offset(l), sizes_[l + 1]};
}

void Mlp::Initialize(core::Rng& rng) {
  for (int l = 0; l < num_layers(); ++l) {
    const double bound = std::sqrt(6.0 / sizes_[l]);
    Eigen::Map<MatrixXf> w = weight(l);
    for (Eigen::Index j = 0; j < w.cols(); ++j) {
      for (Eigen::Index i = 0; i < w.rows(); ++i) {
        w(i, j) = static_cast<float>((2.0 * rng.UniformDouble() - 1.0) * bound);
      }
    }
    bias(l).setZero();
  }
}

void Mlp::Forward(int batch, MlpWorkspace& ws) const {
  FIREFLEET_THROW_UNLESS(batch >= 0 && batch <= ws.capacity_, "MLP batch ", batch,
                         " exceeds workspace capacity ", ws.capacity_);
  FIREFLEET_THROW_UNLESS(ws.sizes_ == sizes_, "MLP workspace was made for another network shape");
  const int layers = num_layers();
  for (int l = 0; l < layers; ++l) {
    auto out = ws.act_[l + 1].leftCols(batch);
    out.noalias() = weight(l) * ws.act_[l].leftCols(batch);
    out.colwise() += bias(l);
    if (l + 1 < layers) out = out.cwiseMax(0.0f);
  }
}

void Mlp::Backward(int batch, MlpWorkspace& ws, std::span<float> grad) const {
  FIREFLEET_THROW_UNLESS(static_cast<std::int64_t>(grad.size()) == num_params(),
                         "gradient buffer has ", grad.size(), " floats, the network has ",
                         num_params());
  FIREFLEET_THROW_UNLESS(batch >= 0 && batch <= ws.capacity_, "MLP batch ", batch,
                         " exceeds workspace capacity ", ws.capacity_);
  for (int l = num_layers() - 1; l >= 0; --l) {
    const auto delta = ws.delta_[l + 1].leftCols(batch);
    const auto a = ws.act_[l].leftCols(batch);
    Eigen::Map<MatrixXf> dw(grad.data() + offsets_[l], sizes_[l + 1], sizes_[l]);
    Eigen::Map<VectorXf> db(grad.data() + bias_offset(l), sizes_[l + 1]);
    dw.noalias() = delta * a.transpose();
    db.noalias() = delta.rowwise().sum();
    if (l > 0) {
      // dLoss/dz_l = W_l^T dLoss/dz_{l+1}, masked by ReLU'(z_l) (a_l > 0 exactly where z_l > 0).
      auto prev = ws.delta_[l].leftCols(batch);
      prev.noalias() = weight(l).transpose() * delta;
      prev.array() *= (a.array() > 0.0f).cast<float>();
    }
  }
}

MlpWorkspace::MlpWorkspace(const Mlp& net, int capacity) : sizes_(net.sizes()) {
  Reserve(std::max(1, capacity));
}

void MlpWorkspace::Reserve(int capacity) {
  if (capacity <= capacity_) return;
  capacity_ = capacity;
  act_.resize(sizes_.size());
  delta_.resize(sizes_.size());
  for (size_t l = 0; l < sizes_.size(); ++l) {
    act_[l].setZero(sizes_[l], capacity_);
    delta_[l].setZero(l == 0 ? 0 : sizes_[l], capacity_);
  }
}

}  // namespace firefleet::learning
