// The corpus replay: runs every file of the given folders through a fuzz target's
// LLVMFuzzerTestOneInput, so the seed corpus and every kept crashing input are a regression
// test of the normal suite (built with gcc, no libFuzzer). A crash or an expectation failure
// aborts with the file named on stderr; a missing folder, or no input at all, fails. Files
// whose names begin with '.' (.gitkeep) are not inputs.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
    namespace fs = std::filesystem;
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s FOLDER...\n", argv[0]);
        return 2;
    }
    std::size_t files = 0;
    for (int i = 1; i < argc; ++i) {
        std::error_code ec;
        if (!fs::is_directory(argv[i], ec)) {
            std::fprintf(stderr, "%s: not a folder\n", argv[i]);
            return 2;
        }
        std::vector<fs::path> paths;
        for (const auto& e : fs::directory_iterator(argv[i]))
            if (e.is_regular_file() && e.path().filename().string()[0] != '.') paths.push_back(e.path());
        std::sort(paths.begin(), paths.end());
        for (const fs::path& p : paths) {
            std::ifstream in(p, std::ios::binary);
            const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            std::fprintf(stderr, "replay %s (%zu bytes)\n", p.string().c_str(), bytes.size());
            LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
            ++files;
        }
    }
    std::printf("%zu inputs replayed, none failed\n", files);
    return files > 0 ? 0 : 1;
}
