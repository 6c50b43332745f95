#pragma once
// Shared by the importer suites: `f` must throw mg::Error whose message contains every needle
// (the file, the field at fault, the reason).
#include <QtTest>
#include <functional>
#include <string>
#include <vector>

#include "graph/error.h"

inline void expectError(const std::function<void()>& f, const std::vector<std::string>& needles) {
    try {
        f();
    } catch (const mg::Error& e) {
        const std::string m = e.what();
        for (const auto& n : needles) QVERIFY2(m.find(n) != std::string::npos, m.c_str());
        return;
    }
    QFAIL("no mg::Error");
}
