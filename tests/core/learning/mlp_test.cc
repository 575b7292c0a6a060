// The MLP: shapes, flat storage, and back-propagation checked against finite differences.
#include "runtime/core/learning/mlp.h"

#include <gtest/gtest.h>

#include <cmath>

#include "runtime/core/check.h"

namespace firefleet::learning {
namespace {

// Loss 0.5 * sum((output - y)^2) over a batch, and its gradient w.r.t. the output.
double HalfSquaredLoss(const Mlp& net, MlpWorkspace& ws, const MatrixXf& x, const MatrixXf& y) {
  ws.input(static_cast<int>(x.cols())) = x;
  net.Forward(static_cast<int>(x.cols()), ws);
  const MatrixXf diff = ws.output(static_cast<int>(x.cols())) - y;
  return 0.5 * diff.cast<double>().squaredNorm();
}

TEST(Mlp, ParameterViewsAliasTheFlatBuffer) {
  Mlp net({3, 4, 2});
  EXPECT_EQ(net.num_params(), 4 * 3 + 4 + 2 * 4 + 2);
  net.weight(1)(1, 2) = 7.0f;  // column-major W_1 (2 x 4): element (1, 2) at 1 + 2 * 2
  EXPECT_EQ(net.params()[net.weight_offset(1) + 1 + 2 * 2], 7.0f);
  net.bias(0)(3) = -1.5f;
  EXPECT_EQ(net.params()[net.bias_offset(0) + 3], -1.5f);
  EXPECT_EQ(net.bias_offset(0), 12);
  EXPECT_EQ(net.weight_offset(1), 16);
}

TEST(Mlp, ForwardMatchesHandComputation) {
  Mlp net({2, 2, 1});
  net.weight(0) << 1.0f, -1.0f, 2.0f, 0.5f;  // rows: [1 -1], [2 0.5]
  net.bias(0) << 0.0f, -1.0f;
  net.weight(1) << 3.0f, -2.0f;
  net.bias(1) << 0.25f;
  MlpWorkspace ws(net, 2);
  ws.input(2) << 1.0f, 0.0f,   // sample 0 = (1, 2), sample 1 = (0, 4)
      2.0f, 4.0f;
  net.Forward(2, ws);
  // Sample 0: z = (1 - 2, 2 + 1 - 1) = (-1, 2) -> relu (0, 2) -> 3*0 - 2*2 + 0.25 = -3.75.
  // Sample 1: z = (0 - 4, 0 + 2 - 1) = (-4, 1) -> relu (0, 1) -> -2 + 0.25 = -1.75.
  EXPECT_FLOAT_EQ(ws.output(2)(0, 0), -3.75f);
  EXPECT_FLOAT_EQ(ws.output(2)(0, 1), -1.75f);
}

// Central finite differences on every parameter of every layer of a 3-layer network, in double
// precision arithmetic on the float loss; tolerance 2e-3 relative to the gradient scale.
TEST(Mlp, GradientMatchesFiniteDifferencesInEveryLayer) {
  core::Rng rng(7);
  Mlp net({5, 7, 6, 3});
  net.Initialize(rng);
  for (float& p : net.params()) p += 0.05f * static_cast<float>(rng.UniformDouble() - 0.5);
  const int batch = 4;
  MatrixXf x(5, batch);
  MatrixXf y(3, batch);
  for (int j = 0; j < batch; ++j) {
    for (int i = 0; i < 5; ++i) x(i, j) = static_cast<float>(2.0 * rng.UniformDouble() - 1.0);
    for (int i = 0; i < 3; ++i) y(i, j) = static_cast<float>(rng.UniformDouble());
  }
  MlpWorkspace ws(net, batch);
  HalfSquaredLoss(net, ws, x, y);
  ws.output_grad(batch) = ws.output(batch) - y;
  std::vector<float> grad(net.num_params());
  net.Backward(batch, ws, grad);

  const double scale = Eigen::Map<const VectorXf>(grad.data(), grad.size()).cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 1e-3);
  const float h = 1e-3f;
  for (int l = 0; l < net.num_layers(); ++l) {
    double worst = 0.0;
    const std::int64_t begin = net.weight_offset(l);
    const std::int64_t end = net.bias_offset(l) + net.sizes()[l + 1];
    for (std::int64_t i = begin; i < end; ++i) {
      const float saved = net.params()[i];
      net.params()[i] = saved + h;
      const double up = HalfSquaredLoss(net, ws, x, y);
      net.params()[i] = saved - h;
      const double down = HalfSquaredLoss(net, ws, x, y);
      net.params()[i] = saved;
      const double numeric = (up - down) / (2.0 * h);
      worst = std::max(worst, std::abs(numeric - grad[i]) / scale);
    }
    EXPECT_LT(worst, 2e-3) << "layer " << l;
  }
}

TEST(Mlp, WorkspaceCapacityIsEnforced) {
  Mlp net({2, 3, 1});
  MlpWorkspace ws(net, 4);
  EXPECT_THROW(net.Forward(5, ws), Error);
  ws.Reserve(8);
  EXPECT_EQ(ws.capacity(), 8);
  EXPECT_NO_THROW(net.Forward(5, ws));
  Mlp other({3, 3, 1});
  EXPECT_THROW(other.Forward(1, ws), Error);
}

TEST(Mlp, InitializationIsDeterministicAndBounded) {
  core::Rng a(3), b(3);
  Mlp n1({10, 20, 9}), n2({10, 20, 9});
  n1.Initialize(a);
  n2.Initialize(b);
  EXPECT_TRUE(std::equal(n1.params().begin(), n1.params().end(), n2.params().begin()));
  EXPECT_LE(n1.weight(0).cwiseAbs().maxCoeff(), std::sqrt(6.0f / 10.0f));
  EXPECT_EQ(n1.bias(0).cwiseAbs().maxCoeff(), 0.0f);
}

}  // namespace
}  // namespace firefleet::learning
