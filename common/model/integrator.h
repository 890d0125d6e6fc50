// Classical fourth-order Runge-Kutta, for any state type with + and scalar *.
#pragma once

namespace holdfast::model {

// One RK4 step of x_dot = f(x) over h (f autonomous: inputs held constant,
// the zero-order hold of the paper's piecewise-constant u).
template <typename State, typename Scalar, typename F>
State rk4Step(const F& f, const State& x, const Scalar& h) {
  const State k1 = f(x);
  const State k2 = f(State(x + (h / Scalar(2)) * k1));
  const State k3 = f(State(x + (h / Scalar(2)) * k2));
  const State k4 = f(State(x + h * k3));
  return State(x + (h / Scalar(6)) * (k1 + Scalar(2) * k2 + Scalar(2) * k3 + k4));
}

}  // namespace holdfast::model
