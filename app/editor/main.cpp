#include "editor_app.h"

int main(int argc, char** argv) { return mg::runEditor(argc, argv); }
