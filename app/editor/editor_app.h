#pragma once
// The editor's start: `mesograph [GRAPH] [--view NODE.PORT] [--screenshot FILE.png]
// [--window-size WxH] [--timeout SECONDS]`. With --screenshot it waits for the evaluation to
// finish (the evaluator's idle signal, with a timeout), saves the whole window and quits:
// exit code 0 on success, 1 on bad arguments or an unreadable graph, 2 on a timeout, 3 when
// the picture cannot be written.
namespace mg {

int runEditor(int argc, char** argv);

}  // namespace mg
