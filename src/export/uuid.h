// Stable identifiers for exported photos, annotations and individuals:
// name-based UUIDs (RFC 4122 version 5, SHA-1), so exporting the same run
// twice gives the same ids.
#ifndef DOAC_EXPORT_UUID_H_
#define DOAC_EXPORT_UUID_H_

#include <array>
#include <cstdint>
#include <string>

namespace doac {

using Uuid = std::array<uint8_t, 16>;

// The SHA-1 digest of `data` (20 bytes).
std::array<uint8_t, 20> Sha1(const std::string& data);

// UUIDv5 of `name` in `ns`.
Uuid UuidV5(const Uuid& ns, const std::string& name);
// "xxxxxxxx-xxxx-5xxx-yxxx-xxxxxxxxxxxx", lower case.
std::string UuidString(const Uuid& u);
// Parses the 36-character form; throws doac::Error for anything else.
Uuid ParseUuid(const std::string& s);

// RFC 4122's URL namespace, and doac's own: UuidV5(url, "https://doac/export").
const Uuid& UrlNamespace();
const Uuid& DoacNamespace();

// UuidString(UuidV5(DoacNamespace(), name)).
std::string DoacUuid(const std::string& name);

}  // namespace doac

#endif  // DOAC_EXPORT_UUID_H_
