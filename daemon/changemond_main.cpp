// changemond: the change-monitoring service.
#include <changemon/version.h>

#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--version")) {
      std::printf("changemond %s\n", CHANGEMON_VERSION);
      return 0;
    }
  }
  std::fprintf(stderr, "changemond: the service is not built yet (see issue [5/6])\n");
  return 1;
}
