#include "cancel_token_store.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "trajswarm/core/error.hpp"

namespace trajswarm::cli {
namespace {

std::string env(const char* name) {
    const char* value = std::getenv(name);
    return value == nullptr ? std::string() : std::string(value);
}

// Request ids are free text: the file name keeps [A-Za-z0-9._-] and hex-escapes the rest.
std::string file_name(const std::string& request_id) {
    static const char kHex[] = "0123456789abcdef";
    std::string name;
    for (const char c : request_id) {
        const auto byte = static_cast<unsigned char>(c);
        if (std::isalnum(byte) != 0 || c == '.' || c == '_' || c == '-') {
            name += c;
        } else {
            name += '%';
            name += kHex[byte >> 4];
            name += kHex[byte & 0xf];
        }
    }
    if (name.empty() || name[0] == '.') {
        name.insert(0, "%");  // never a hidden file or "." / ".."
    }
    return name;
}

// mkdir -p with mode 0700 for the directories it creates.
void make_private_dirs(const std::string& path) {
    for (std::size_t slash = path.find('/', 1);; slash = path.find('/', slash + 1)) {
        const std::string prefix = path.substr(0, slash);
        if (::mkdir(prefix.c_str(), 0700) != 0 && errno != EEXIST) {
            throw Error("cancel token: cannot create '" + prefix + "': " + std::strerror(errno));
        }
        if (slash == std::string::npos) {
            return;
        }
    }
}

}  // namespace

std::string cancel_token_dir() {
    if (const std::string dir = env("TRAJSWARM_TOKEN_DIR"); !dir.empty()) {
        return dir;
    }
    if (const std::string runtime = env("XDG_RUNTIME_DIR"); !runtime.empty()) {
        return runtime + "/trajswarm/cancel-tokens";
    }
    if (const std::string home = env("HOME"); !home.empty()) {
        return home + "/.local/state/trajswarm/cancel-tokens";
    }
    return "/tmp/trajswarm-" + std::to_string(::getuid()) + "/cancel-tokens";
}

void store_cancel_token(const std::string& request_id, const std::string& token) {
    const std::string dir = cancel_token_dir();
    make_private_dirs(dir);
    const std::string path = dir + "/" + file_name(request_id);
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (fd < 0) {
        throw Error("cancel token: cannot write '" + path + "': " + std::strerror(errno));
    }
    const std::string line = token + "\n";
    const bool written = ::fchmod(fd, 0600) == 0 &&
                         ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
    const int saved = errno;
    ::close(fd);
    if (!written) {
        throw Error("cancel token: cannot write '" + path + "': " + std::strerror(saved));
    }
}

std::optional<std::string> load_cancel_token(const std::string& request_id) {
    std::ifstream in(cancel_token_dir() + "/" + file_name(request_id));
    std::string token;
    if (!(in >> token) || token.empty()) {
        return std::nullopt;
    }
    return token;
}

void remove_cancel_token(const std::string& request_id) {
    ::unlink((cancel_token_dir() + "/" + file_name(request_id)).c_str());
}

}  // namespace trajswarm::cli
