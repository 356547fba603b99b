#include "darwin/controller/cart_table.hpp"

#include <cmath>

namespace darwin::controller {

std::string validate(const CartTableParams& p) {
  if (!std::isfinite(p.com_height) || p.com_height <= 0.0)
    return "cart-table: com_height z_c must be a positive finite height in metres";
  if (!std::isfinite(p.period) || p.period <= 0.0)
    return "cart-table: period T must be positive and finite";
  if (!std::isfinite(p.gravity) || p.gravity <= 0.0)
    return "cart-table: gravity must be positive and finite";
  return {};
}

Result<CartTableModel> CartTableModel::create(const CartTableParams& p) {
  if (auto err = validate(p); !err.empty()) return Error{err};
  const double T = p.period;
  CartTableModel m;
  m.params = p;
  m.A << 1, T, T * T / 2, 0, 1, T, 0, 0, 1;
  m.B << T * T * T / 6, T * T / 2, T;
  m.C << 1, 0, -p.com_height / p.gravity;
  return m;
}

}  // namespace darwin::controller
