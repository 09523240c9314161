#include "spinshear/engine/size_distribution.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numeric>

#include "spinshear/engine/random.hpp"
#include "spinshear/engine/scene.hpp"

namespace spinshear::engine {

namespace {

// Radii outside the range declared for the uniform kind's bounds, [a/4, 4a], are cut off (a
// lognormal tail; the declared ranges keep the other kinds inside): a contact of a disk much
// smaller than a would need a shorter Δt.
constexpr double kSmallest = size_parameters::min.lower->value;
constexpr double kLargest = size_parameters::min.upper->value;

// Φ⁻¹(p): Acklam's rational approximation, refined by one Halley step on erfc.
double normal_quantile(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  double x;
  if (p < 0.02425) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else if (p <= 1.0 - 0.02425) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  } else {
    const double q = std::sqrt(-2.0 * std::log(1.0 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
  const double u = e * std::sqrt(2.0 * M_PI) * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

// The radii in ascending order (the quantiles of the distribution, or its two sizes).
std::vector<double> sorted_radii(const SizeDistribution& s, std::uint64_t count) {
  std::vector<double> radii(count);
  const double n = static_cast<double>(count);
  switch (s.kind) {
    case SizeKind::monodisperse:
      std::fill(radii.begin(), radii.end(), kRadius);
      break;
    case SizeKind::bidisperse: {
      const auto small = static_cast<std::uint64_t>(std::llround(s.fraction * n));
      for (std::uint64_t k = 0; k < count; ++k) radii[k] = k < small ? kRadius : s.ratio * kRadius;
      break;
    }
    case SizeKind::uniform:
      for (std::uint64_t k = 0; k < count; ++k)
        radii[k] = s.min + (s.max - s.min) * ((static_cast<double>(k) + 0.5) / n);
      break;
    case SizeKind::given:
      radii = s.radii;
      std::sort(radii.begin(), radii.end());
      break;
    case SizeKind::lognormal: {
      const double mu = -0.5 * s.sigma * s.sigma;  // the mean radius is a
      for (std::uint64_t k = 0; k < count; ++k)
        radii[k] = std::clamp(
            kRadius * std::exp(mu + s.sigma * normal_quantile((static_cast<double>(k) + 0.5) / n)),
            kSmallest, kLargest);
      break;
    }
  }
  return radii;
}

std::string shortest(double value) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, value).ptr;
  return std::string(text, end);
}

[[noreturn]] void refuse(const std::string& message) {
  throw SceneError("size_distribution", "size_distribution: " + message);
}

}  // namespace

double SizeDistribution::mean_square_radius() const {
  switch (kind) {
    case SizeKind::monodisperse:
      return kRadius * kRadius;
    case SizeKind::bidisperse:
      return (fraction + (1.0 - fraction) * ratio * ratio) * kRadius * kRadius;
    case SizeKind::uniform:
      return (min * min + min * max + max * max) / 3.0;
    case SizeKind::lognormal:
      return std::exp(sigma * sigma) * kRadius * kRadius;
    case SizeKind::given: {
      double sum = 0.0;
      for (double r : sorted_radii(*this, radii.size())) sum += r * r;
      return radii.empty() ? kRadius * kRadius : sum / static_cast<double>(radii.size());
    }
  }
  return kRadius * kRadius;
}

double SizeDistribution::max_radius(std::uint64_t count) const {
  switch (kind) {
    case SizeKind::monodisperse:
      return kRadius;
    case SizeKind::bidisperse:
      return ratio * kRadius;
    case SizeKind::uniform:
      return max;
    case SizeKind::lognormal: {  // the top quantile
      const double n = static_cast<double>(std::max<std::uint64_t>(count, 1));
      return std::clamp(
          kRadius * std::exp(-0.5 * sigma * sigma + sigma * normal_quantile((n - 0.5) / n)),
          kSmallest, kLargest);
    }
    case SizeKind::given:
      return radii.empty() ? kRadius : *std::max_element(radii.begin(), radii.end());
  }
  return kRadius;
}

double SizeDistribution::min_radius(std::uint64_t count) const {
  switch (kind) {
    case SizeKind::monodisperse:
    case SizeKind::bidisperse:  // the small radius is a
      return kRadius;
    case SizeKind::uniform:
      return min;
    case SizeKind::lognormal: {  // the bottom quantile
      const double n = static_cast<double>(std::max<std::uint64_t>(count, 1));
      return std::clamp(kRadius * std::exp(-0.5 * sigma * sigma + sigma * normal_quantile(0.5 / n)),
                        kSmallest, kLargest);
    }
    case SizeKind::given:
      return radii.empty() ? kRadius : *std::min_element(radii.begin(), radii.end());
  }
  return kRadius;
}

bool SizeDistribution::operator==(const SizeDistribution& o) const {
  if (kind != o.kind) return false;
  switch (kind) {
    case SizeKind::monodisperse:
      return true;
    case SizeKind::bidisperse:
      return ratio == o.ratio && fraction == o.fraction;
    case SizeKind::uniform:
      return min == o.min && max == o.max;
    case SizeKind::lognormal:
      return sigma == o.sigma;
    case SizeKind::given:
      return radii == o.radii;
  }
  return false;
}

SizeDistribution given_sizes(std::vector<double> radii) {
  SizeDistribution s;
  if (std::all_of(radii.begin(), radii.end(), [](double r) { return r == kRadius; })) return s;
  s.kind = SizeKind::given;
  s.radii = std::move(radii);
  return s;
}

std::string_view to_string(SizeKind kind) {
  switch (kind) {
    case SizeKind::monodisperse:
      return "monodisperse";
    case SizeKind::bidisperse:
      return "bidisperse";
    case SizeKind::uniform:
      return "uniform";
    case SizeKind::lognormal:
      return "lognormal";
    case SizeKind::given:
      return "given";
  }
  return "monodisperse";
}

std::string to_string(const SizeDistribution& s) {
  std::string text(to_string(s.kind));
  switch (s.kind) {
    case SizeKind::monodisperse:
      break;
    case SizeKind::bidisperse:
      text += ",ratio=" + shortest(s.ratio) + ",fraction=" + shortest(s.fraction);
      break;
    case SizeKind::uniform:
      text += ",min=" + shortest(s.min) + ",max=" + shortest(s.max);
      break;
    case SizeKind::lognormal:
      text += ",sigma=" + shortest(s.sigma);
      break;
    case SizeKind::given:
      text += ",disks=" + std::to_string(s.radii.size());
      break;
  }
  return text;
}

SizeDistribution size_distribution_from_string(std::string_view text) {
  SizeDistribution s;
  // Items separated by commas: the kind (bare or as kind=...), then key=value, in any order.
  std::vector<std::pair<std::string_view, std::string_view>> items;
  std::string_view kind;
  for (std::string_view rest = text; !rest.empty();) {
    const std::size_t next = rest.find(',');
    const std::string_view item = rest.substr(0, next);
    rest = next == std::string_view::npos ? "" : rest.substr(next + 1);
    const std::size_t equals = item.find('=');
    if (equals == std::string_view::npos && kind.empty() && items.empty()) {
      kind = item;
    } else if (equals == std::string_view::npos) {
      refuse(std::string("'").append(item).append("' is not key=value (e.g. ratio=1.4)"));
    } else if (item.substr(0, equals) == "kind") {
      kind = item.substr(equals + 1);
    } else {
      items.emplace_back(item.substr(0, equals), item.substr(equals + 1));
    }
  }
  bool known = false;
  for (SizeKind k :
       {SizeKind::monodisperse, SizeKind::bidisperse, SizeKind::uniform, SizeKind::lognormal})
    if (kind == to_string(k)) {
      s.kind = k;
      known = true;
    }
  if (!known)
    refuse(std::string("kind must be 'monodisperse', 'bidisperse', 'uniform' or 'lognormal', "
                       "got '")
               .append(kind)
               .append("'"));
  for (const auto& [key, value] : items) {
    double number = 0;
    const auto parsed = std::from_chars(value.data(), value.data() + value.size(), number);
    if (parsed.ec != std::errc{} || parsed.ptr != value.data() + value.size() || value.empty())
      refuse(std::string(key).append(" = '").append(value).append("' is not a number"));
    double* field = nullptr;
    if (s.kind == SizeKind::bidisperse && key == "ratio") field = &s.ratio;
    if (s.kind == SizeKind::bidisperse && key == "fraction") field = &s.fraction;
    if (s.kind == SizeKind::uniform && key == "min") field = &s.min;
    if (s.kind == SizeKind::uniform && key == "max") field = &s.max;
    if (s.kind == SizeKind::lognormal && key == "sigma") field = &s.sigma;
    if (field == nullptr) {
      const char* keys = s.kind == SizeKind::bidisperse  ? "ratio and fraction"
                         : s.kind == SizeKind::uniform   ? "min and max"
                         : s.kind == SizeKind::lognormal ? "sigma"
                                                         : "none";
      refuse(std::string("a ")
                 .append(kind)
                 .append(" distribution has no key '")
                 .append(key)
                 .append("' (its keys: ")
                 .append(keys)
                 .append(")"));
    }
    *field = number;
  }
  validate(s);
  return s;
}

void validate(const SizeDistribution& s) {
  auto check = [](const ParameterSpec& spec, double value) {
    if (!spec.allows(value)) refuse(spec.refusal(value));
  };
  namespace p = size_parameters;
  switch (s.kind) {
    case SizeKind::monodisperse:
      break;
    case SizeKind::bidisperse:
      check(p::ratio, s.ratio);
      check(p::fraction, s.fraction);
      break;
    case SizeKind::uniform:
      check(p::min, s.min);
      check(p::max, s.max);
      if (!(s.min < s.max))
        refuse("min must be < max, got min = " + ParameterSpec::number(s.min, 10) +
               ", max = " + ParameterSpec::number(s.max, 10));
      break;
    case SizeKind::lognormal:
      check(p::sigma, s.sigma);
      break;
    case SizeKind::given:
      for (double r : s.radii)
        if (!(r >= kSmallest && r <= kLargest))
          refuse("every radius must be in [" + ParameterSpec::number(kSmallest) + ", " +
                 ParameterSpec::number(kLargest) + "] [a], got " + ParameterSpec::number(r, 10));
      break;
  }
}

std::vector<double> disk_radii(const SizeDistribution& sizes, std::uint64_t count,
                               std::uint64_t seed) {
  if (sizes.monodisperse()) return {};
  if (sizes.kind == SizeKind::given) return sizes.radii;
  std::vector<double> radii = sorted_radii(sizes, count);
  Random random(seed, kSizes);  // which id gets which radius
  for (std::size_t k = radii.size(); k > 1; --k) std::swap(radii[k - 1], radii[random.below(k)]);
  return radii;
}

double sum_square_radii(const SizeDistribution& sizes, std::uint64_t count) {
  double sum = 0.0;
  for (double r : sorted_radii(sizes, count)) sum += r * r;
  return sum;
}

}  // namespace spinshear::engine
