// peakcast data_gen — a Field from one templated formula: Model::eval<T>(q, out) writes every
// channel at box coordinate q; T = double gives values, T = Dual3 exact gradients.
#pragma once

#include <array>

#include "core/vec.h"
#include "data_gen/dual.h"
#include "data_gen/generator.h"

namespace peakcast::datagen {

template <class Model>
class TemplatedField final : public Field {
 public:
  explicit TemplatedField(Model model) : model_(std::move(model)) {}

  void values(const glm::dvec3& q, double* out) const override {
    model_.template eval<double>(Vec3<double>(q.x, q.y, q.z), out);
  }
  double value(int channel, const glm::dvec3& q) const override {
    std::array<double, Model::kChannels> out{};
    values(q, out.data());
    return out[std::size_t(channel)];
  }
  glm::dvec3 gradient(int channel, const glm::dvec3& q) const override {
    std::array<Dual3, Model::kChannels> out{};
    model_.template eval<Dual3>(
        Vec3<Dual3>(Dual3::variable(q.x, 0), Dual3::variable(q.y, 1), Dual3::variable(q.z, 2)), out.data());
    return out[std::size_t(channel)].d;
  }
  const Model& model() const { return model_; }

 private:
  Model model_;
};

}  // namespace peakcast::datagen
