#include "report.h"

#include <sys/utsname.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include "bench_harness.h"
#include "git_commit.h"  // generated at build time (git_commit.cmake)

#ifndef BOXWOOD_GIT_COMMIT
#define BOXWOOD_GIT_COMMIT "unknown"
#endif
#ifndef BOXWOOD_CXX_FLAGS
#define BOXWOOD_CXX_FLAGS "unknown"
#endif
#ifndef BOXWOOD_BUILD_TYPE
#define BOXWOOD_BUILD_TYPE "unknown"
#endif

namespace boxwood::bench {

namespace {

using Json = nlohmann::ordered_json;

std::string cpu_model() {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("model name", 0) == 0) {
            const auto colon = line.find(':');
            if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
        }
    return "unknown";
}

/// The widest vector ISA this translation unit (compiled with the same flags as boxwood's
/// kernels) was allowed to use.
std::string compiled_isa() {
#if defined(__AVX512F__)
    return "avx512";
#elif defined(__AVX2__)
    return "avx2";
#elif defined(__AVX__)
    return "avx";
#elif defined(__SSE4_2__)
    return "sse4.2";
#else
    return "sse2";
#endif
}

std::string fixed(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

}  // namespace

void add_provenance(Json& report) {
    utsname u{};
    uname(&u);
    report["machine"] = {{"cpu", cpu_model()},
                         {"logical_cores", std::thread::hardware_concurrency()},
                         {"os", std::string(u.sysname) + " " + u.release + " " + u.machine}};
    report["build"] = {{"compiler", std::string("g++ ") + __VERSION__},
                       {"flags", BOXWOOD_CXX_FLAGS},
                       {"build_type", BOXWOOD_BUILD_TYPE},
                       {"isa", compiled_isa()},
                       {"git_commit", BOXWOOD_GIT_COMMIT}};
}

void print_table(const Json& report) {
    const auto& results = report.at("results");
    std::printf("%s: %s triangles", report.value("scene", std::string("?")).c_str(),
                report.at("triangles").dump().c_str());
    if (report.contains("workloads"))
        for (const auto& [name, w] : report["workloads"].items())
            std::printf(", %s %s rays", name.c_str(), w["rays"].dump().c_str());
    std::printf("\n");
    if (report.contains("camera"))
        std::printf("camera: %s; light: %s\n", report["camera"]["source"].get<std::string>().c_str(),
                    report.contains("light") ? report["light"].dump().c_str() : "-");
    std::printf("median of %d passes after a warm-up (min..max in --json); machine: %s, %s cores; %s; "
                "commit %s\n",
                report["reps"].get<int>(), report["machine"]["cpu"].get<std::string>().c_str(),
                report["machine"]["logical_cores"].dump().c_str(),
                report["build"]["compiler"].get<std::string>().c_str(),
                report["build"]["git_commit"].get<std::string>().c_str());
    if (report["embree"]["requested"].get<bool>() && !report["embree"]["available"].get<bool>())
        std::printf("NOTE: built without Embree: no embree rows\n");

    std::vector<std::string> names;
    if (report.contains("workloads"))
        for (const auto& [name, w] : report["workloads"].items()) names.push_back(name);

    std::printf("\n%-7s %-5s %-16s %-9s %-15s %3s %9s %8s %8s", "system", "accel", "builder", "kernel", "order",
                "thr", "build_ms", "sah", "MB");
    for (const auto& n : names) std::printf(" %9s", (n + "").substr(0, 9).c_str());
    for (const auto& n : names) std::printf(" %6s", ("x" + n.substr(0, 4)).c_str());
    std::printf(" %13s %13s %s\n", "prim n/tri", "diff n/tri", "check");
    for (const auto& r : results) {
        std::printf("%-7s %-5s %-16s %-9s %-15s %3d %9.1f %8s %8s", r["system"].get<std::string>().c_str(),
                    r["accel"].get<std::string>().c_str(), r["builder"].get<std::string>().c_str(),
                    r["kernel"].get<std::string>().c_str(), r.value("order", std::string("-")).c_str(),
                    r["threads"].get<int>(), r["build_ms"].get<double>(),
                    r.contains("sah_cost") ? fixed(r["sah_cost"].get<double>(), 2).c_str() : "-",
                    r.contains("bytes") ? fixed(r["bytes"].get<double>() / 1048576.0, 2).c_str() : "-");
        for (const auto& n : names) {
            const auto& m = r["mrays_per_s"];
            std::string cell = m.contains(n) ? fixed(m[n].get<double>(), 2) : "-";
            if (r.contains("sampled_rays") && m.contains(n)) cell += "*";
            std::printf(" %9s", cell.c_str());
        }
        for (const auto& n : names) {
            const bool has = r.contains("ratio_to_embree") && r["ratio_to_embree"].contains(n);
            std::printf(" %6s", has ? fixed(r["ratio_to_embree"][n].get<double>(), 2).c_str() : "-");
        }
        auto counts = [&](const char* w) {
            if (!r.contains("counts") || !r["counts"].contains(w)) return std::string("-");
            return fixed(r["counts"][w]["nodes_per_ray"].get<double>(), 1) + "/" +
                   fixed(r["counts"][w]["triangles_per_ray"].get<double>(), 1);
        };
        std::string check = r["status"].get<std::string>() == "ok" ? "ok" : "WRONG";
        if (r.contains("agreement")) {
            double worst = 1.0;
            for (const auto& [n, a] : r["agreement"].items()) worst = std::min(worst, a.get<double>());
            check += " " + fixed(100.0 * worst, 2) + "%";
        }
        std::printf(" %13s %13s %s\n", counts("primary").c_str(), counts("diffuse").c_str(), check.c_str());
    }
    std::printf("\nMrays/s per workload; x<workload> = ratio to embree's single-ray row at the same thread count\n"
                "(packet rows: to embree's packet16 row on the workloads it ran);\n"
                "n/tri = mean nodes visited / triangles tested per ray (counting pass, closest hit);\n"
                "check = against brute force on a sample, then the lowest agreement with the reference row.\n");
    for (const auto& note : report["notes"]) std::printf("note: %s\n", note.get<std::string>().c_str());
}

}  // namespace boxwood::bench
