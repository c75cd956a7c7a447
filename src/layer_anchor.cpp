// Gives every layer library at least one translation unit, so that a layer whose
// folder is still empty links as an empty archive instead of failing to configure.
namespace ftimu::detail {
[[maybe_unused]] constexpr int kLayerAnchor = 0;
}
