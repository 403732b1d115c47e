// segue-scene-reader: reads one FBX or glTF file through Assimp for a process with threads,
// which cannot fork safely (segue/io/scene.h); not a command of its own.
#include "segue/io/scene.h"

int main(int argc, char** argv) { return segue::scene_reader_main(argc, argv); }
