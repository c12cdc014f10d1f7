/* LD_PRELOAD shim for roscpp programs this package does not build, rosout first: roscpp listens
 * on every interface (0.0.0.0) whatever ROS_HOSTNAME / ROS_IP say, rospy only on the loopback
 * when they name it. This bind() turns a wildcard address into the loopback when the host the
 * node advertises (ROS_HOSTNAME, else ROS_IP, as roscpp reads them) is a loopback name, and
 * leaves every other bind alone. tools/build.sh writes a roscore.xml (ROS_ETC_DIR) that starts
 * rosout with it; door_interface_cpp carries the same rule compiled in. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <netinet/in.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>

static int local_host_only(void) {
  const char* host = getenv("ROS_HOSTNAME");
  if (host == NULL || host[0] == '\0') host = getenv("ROS_IP");
  if (host == NULL) return 0;
  return strcmp(host, "localhost") == 0 || strncmp(host, "127.", 4) == 0 || strcmp(host, "::1") == 0;
}

typedef int (*bind_fn)(int, const struct sockaddr*, socklen_t);

int bind(int fd, const struct sockaddr* address, socklen_t length) {
  static bind_fn real_bind = NULL;
  if (real_bind == NULL) real_bind = (bind_fn)dlsym(RTLD_NEXT, "bind");
  if (address != NULL && local_host_only()) {
    if (address->sa_family == AF_INET && length >= sizeof(struct sockaddr_in)) {
      struct sockaddr_in local;
      memcpy(&local, address, sizeof(local));
      if (local.sin_addr.s_addr == htonl(INADDR_ANY)) {
        local.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        return real_bind(fd, (const struct sockaddr*)&local, sizeof(local));
      }
    } else if (address->sa_family == AF_INET6 && length >= sizeof(struct sockaddr_in6)) {
      struct sockaddr_in6 local;
      memcpy(&local, address, sizeof(local));
      if (IN6_IS_ADDR_UNSPECIFIED(&local.sin6_addr)) {
        local.sin6_addr = in6addr_loopback;
        return real_bind(fd, (const struct sockaddr*)&local, sizeof(local));
      }
    }
  }
  return real_bind(fd, address, length);
}
