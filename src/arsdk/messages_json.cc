#include "arsdk/messages_json.h"

namespace doac::arsdk {

Json MessageToJson(const Message& m) {
  return std::visit(
      [](const auto& v) {
        using M = std::decay_t<decltype(v)>;
        Json j = {{"msg", M::kName}};
        M::Fields(v, [&j](const char* name, const auto& x) {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, uint8_t> || std::is_same_v<T, int8_t>) {
            j[name] = static_cast<int>(x);
          } else {
            j[name] = x;
          }
        });
        return j;
      },
      m);
}

}  // namespace doac::arsdk
