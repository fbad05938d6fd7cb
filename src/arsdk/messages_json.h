// JSON views of ARSDK messages, for `doac arsdk-selftest` and logs:
// {"msg": "ardrone3.Piloting.PCMD", "flag": 1, "roll": 0, ...}, with the
// argument names of the XML definitions and enums as integers.
#ifndef DOAC_ARSDK_MESSAGES_JSON_H_
#define DOAC_ARSDK_MESSAGES_JSON_H_

#include "arsdk/messages.h"
#include "core/config.h"

namespace doac::arsdk {

Json MessageToJson(const Message& m);

}  // namespace doac::arsdk

#endif  // DOAC_ARSDK_MESSAGES_JSON_H_
