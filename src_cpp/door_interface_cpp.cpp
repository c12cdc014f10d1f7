// open_door / close_door in roscpp: the same contract as the Python door interface
// (rosplan_multirobot.ros.nodes.door_interface), to show the messages are language-neutral.
//
// Params: ~robot_name, ~pddl_action_name (open_door | close_door), ~robot_param_key (v),
// ~door_param_key (d), ~knowledge_base, ~apply_effects, ~duration_noise, ~seed,
// ~door_service (/set_door), ~nav_door_service (optional).
// A dispatch is executed only when the action name, the robot and every operator parameter
// match; at-start effects go to the knowledge base before ACTION_ENABLED, at-end effects before
// ACTION_SUCCEEDED_TO_GOAL_STATE. open_door opens at its start, close_door closes at its end,
// so no robot meets a door closing mid-way. Each action runs in its own thread.
//
// Sockets bind as rospy's do: roscpp listens on every interface (0.0.0.0) whatever
// ROS_HOSTNAME / ROS_IP say, rospy only on the loopback when they name it. The bind() below
// interposes libc's for this process (roscpp's XML-RPC and TCPROS servers call it through the
// PLT) and turns a wildcard address into the loopback when the node's host is local.
#include <dlfcn.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <ros/network.h>
#include <ros/ros.h>
#include <diagnostic_msgs/KeyValue.h>
#include <rosplan_dispatch_msgs/ActionDispatch.h>
#include <rosplan_dispatch_msgs/ActionFeedback.h>
#include <rosplan_knowledge_msgs/GetDomainOperatorDetailsService.h>
#include <rosplan_knowledge_msgs/GetDomainPredicateDetailsService.h>
#include <rosplan_knowledge_msgs/KnowledgeItem.h>
#include <rosplan_knowledge_msgs/KnowledgeUpdateServiceArray.h>
#include <rosplan_multirobot/SetDoor.h>

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace rm = rosplan_multirobot;

namespace {

const std::string kCancel = "cancel_action";

struct Formula {
  std::string predicate;
  std::vector<std::string> params;  // operator parameter names
};

std::vector<Formula> formulas(const std::vector<rosplan_knowledge_msgs::DomainFormula>& in) {
  std::vector<Formula> out;
  for (const auto& f : in) {
    Formula g{f.name, {}};
    for (const auto& kv : f.typed_parameters) g.params.push_back(kv.key);
    out.push_back(g);
  }
  return out;
}

std::string strip_q(const std::string& s) { return (!s.empty() && s[0] == '?') ? s.substr(1) : s; }

class DoorInterface {
 public:
  DoorInterface() : pnh_("~") {
    pnh_.param<std::string>("robot_name", robot_, "");
    pnh_.param<std::string>("pddl_action_name", action_, "");
    pnh_.param<std::string>("robot_param_key", robot_key_, "v");
    pnh_.param<std::string>("door_param_key", door_key_, "d");
    std::string kb;
    pnh_.param<std::string>("knowledge_base", kb, "rosplan_knowledge_base");
    while (!kb.empty() && kb[0] == '/') kb.erase(0, 1);
    kb_ = "/" + kb;
    pnh_.param("apply_effects", apply_effects_, true);
    pnh_.param("duration_noise", noise_, 0.0);
    int seed = 0;
    pnh_.param("seed", seed, 0);
    rng_.seed(static_cast<unsigned>(seed));
    std::string door_service, nav_door_service;
    pnh_.param<std::string>("door_service", door_service, "/set_door");
    pnh_.param<std::string>("nav_door_service", nav_door_service, "");
    for (const auto& s : {door_service, nav_door_service})
      if (!s.empty()) door_services_.push_back(s);
    if (robot_.empty() || (action_ != "open_door" && action_ != "close_door"))
      throw std::runtime_error("~robot_name is required and ~pddl_action_name must be open_door "
                               "or close_door (got '" + robot_ + "', '" + action_ + "')");
    opens_ = action_ == "open_door";
    prefix_ = robot_ + "/" + action_ + "(cpp)";
    feedback_pub_ = nh_.advertise<rosplan_dispatch_msgs::ActionFeedback>("/kcl_rosplan/action_feedback", 50);
    dispatch_sub_ = nh_.subscribe("/kcl_rosplan/action_dispatch", 100,
                                  &DoorInterface::onDispatch, this);
    ROS_INFO("%s: ready (robot key '%s', knowledge base %s)", prefix_.c_str(), robot_key_.c_str(),
             kb_.c_str());
  }

 private:
  struct Goal {
    int action_id, plan_id;
    std::map<std::string, std::string> bindings;
    double duration;
    std::atomic<bool> cancelled{false};
  };

  bool fetchOperator() {
    std::lock_guard<std::mutex> l(op_mutex_);
    if (have_op_) return true;
    if (!ros::service::waitForService(kb_ + "/domain/operator_details", ros::Duration(10.0)))
      return false;
    rosplan_knowledge_msgs::GetDomainOperatorDetailsService od;
    od.request.name = action_;
    if (!ros::service::call(kb_ + "/domain/operator_details", od) ||
        od.response.op.formula.name.empty()) {
      ROS_ERROR("%s: no operator '%s' in %s", prefix_.c_str(), action_.c_str(), kb_.c_str());
      return false;
    }
    const auto& op = od.response.op;
    for (const auto& kv : op.formula.typed_parameters) op_params_.push_back(kv.key);
    start_add_ = formulas(op.at_start_add_effects);
    start_del_ = formulas(op.at_start_del_effects);
    end_add_ = formulas(op.at_end_add_effects);
    end_del_ = formulas(op.at_end_del_effects);
    for (const auto* group : {&start_add_, &start_del_, &end_add_, &end_del_}) {
      for (const auto& f : *group) {
        if (predicate_keys_.count(f.predicate)) continue;
        rosplan_knowledge_msgs::GetDomainPredicateDetailsService pd;
        pd.request.name = f.predicate;
        std::vector<std::string> keys;
        if (ros::service::call(kb_ + "/domain/predicate_details", pd))
          for (const auto& kv : pd.response.predicate.typed_parameters) keys.push_back(kv.key);
        predicate_keys_[f.predicate] = keys;
      }
    }
    have_op_ = true;
    return true;
  }

  void onDispatch(const rosplan_dispatch_msgs::ActionDispatch::ConstPtr& msg) {
    try {
      if (msg->name == kCancel) {
        std::lock_guard<std::mutex> l(run_mutex_);
        for (auto& g : running_)
          if (g.second->action_id == msg->action_id &&
              (msg->plan_id == 0 || msg->plan_id == g.second->plan_id))
            g.second->cancelled = true;
        return;
      }
      if (msg->name != action_) {
        ROS_DEBUG("%s: ignore action %d: action '%s' is not '%s'", prefix_.c_str(), msg->action_id,
                  msg->name.c_str(), action_.c_str());
        return;
      }
      if (!fetchOperator()) {
        ROS_WARN("%s: ignore action %d: operator details unavailable", prefix_.c_str(),
                 msg->action_id);
        return;
      }
      auto goal = std::make_shared<Goal>();
      goal->action_id = msg->action_id;
      goal->plan_id = msg->plan_id;
      goal->duration = msg->duration;
      for (const auto& kv : msg->parameters) goal->bindings[kv.key] = kv.value;
      auto robot = goal->bindings.find(robot_key_);
      if (robot == goal->bindings.end() || robot->second != robot_) {
        ROS_DEBUG("%s: ignore action %d: parameter '%s' is not %s", prefix_.c_str(),
                  msg->action_id, robot_key_.c_str(), robot_.c_str());
        return;
      }
      for (const auto& p : op_params_) {
        if (!goal->bindings.count(p)) {
          ROS_DEBUG("%s: ignore action %d: parameter '%s' missing", prefix_.c_str(),
                    msg->action_id, p.c_str());
          return;
        }
      }
      std::pair<int, int> key(msg->plan_id, msg->action_id);
      {
        std::lock_guard<std::mutex> l(run_mutex_);
        if (running_.count(key)) {
          ROS_WARN("%s: action %d of plan %d already running; duplicate ignored", prefix_.c_str(),
                   msg->action_id, msg->plan_id);
          return;
        }
        running_[key] = goal;
      }
      std::thread([this, goal, key] {
        run(*goal);
        std::lock_guard<std::mutex> l(run_mutex_);
        running_.erase(key);
      }).detach();
    } catch (const std::exception& e) {  // a bad message must never kill the node
      ROS_ERROR("%s: cannot handle dispatch of action %d: %s", prefix_.c_str(), msg->action_id,
                e.what());
    }
  }

  bool apply(const Goal& g, const std::vector<Formula>& adds, const std::vector<Formula>& dels) {
    rosplan_knowledge_msgs::KnowledgeUpdateServiceArray srv;
    auto add_items = [&](const std::vector<Formula>& fs, uint8_t type) {
      for (const auto& f : fs) {
        rosplan_knowledge_msgs::KnowledgeItem item;
        item.knowledge_type = rosplan_knowledge_msgs::KnowledgeItem::FACT;
        item.attribute_name = f.predicate;
        const auto& keys = predicate_keys_[f.predicate];
        for (size_t i = 0; i < f.params.size(); ++i) {
          std::string name = strip_q(f.params[i]);
          auto b = g.bindings.find(name);
          diagnostic_msgs::KeyValue kv;
          kv.key = i < keys.size() ? keys[i] : name;
          kv.value = b != g.bindings.end() ? b->second : name;  // else a domain constant
          item.values.push_back(kv);
        }
        srv.request.update_type.push_back(type);
        srv.request.knowledge.push_back(item);
      }
    };
    // deletes first: delete-and-add of one fact at one instant leaves it true (PDDL 2.1)
    add_items(dels, rosplan_knowledge_msgs::KnowledgeUpdateServiceArray::Request::REMOVE_KNOWLEDGE);
    add_items(adds, rosplan_knowledge_msgs::KnowledgeUpdateServiceArray::Request::ADD_KNOWLEDGE);
    if (srv.request.knowledge.empty()) return true;
    if (!ros::service::call(kb_ + "/update_array", srv) || !srv.response.success) {
      ROS_ERROR("%s: knowledge base refused the effects of action %d", prefix_.c_str(),
                g.action_id);
      return false;
    }
    return true;
  }

  void feedback(const Goal& g, int status, const std::string& reason = "") {
    rosplan_dispatch_msgs::ActionFeedback fb;
    fb.action_id = g.action_id;
    fb.plan_id = g.plan_id;
    fb.status = status;
    diagnostic_msgs::KeyValue kv;
    kv.key = "action_name"; kv.value = action_; fb.information.push_back(kv);
    kv.key = "robot"; kv.value = robot_; fb.information.push_back(kv);
    if (!reason.empty()) { kv.key = "reason"; kv.value = reason; fb.information.push_back(kv); }
    feedback_pub_.publish(fb);
  }

  std::string setDoor(const std::string& door) {
    for (const auto& name : door_services_) {
      if (!ros::service::waitForService(name, ros::Duration(10.0))) return name + " unavailable";
      rm::SetDoor srv;
      srv.request.door = door;
      srv.request.open = opens_;
      if (!ros::service::call(name, srv)) return name + " call failed";
      if (!srv.response.success) return name + " refused door '" + door + "': " + srv.response.message;
    }
    return "";
  }

  bool wait(const Goal& g, double seconds) {  // ROS time (sim time under use_sim_time)
    ros::Time end = ros::Time::now() + ros::Duration(std::max(0.0, seconds));
    while (ros::ok() && !g.cancelled) {
      if (ros::Time::now() >= end) return true;
      ros::Duration(0.02).sleep();
    }
    return false;
  }

  double sampleDuration(double planned) {
    std::lock_guard<std::mutex> l(rng_mutex_);
    if (noise_ <= 0.0) return std::max(0.0, planned);
    std::uniform_real_distribution<double> f(1.0 - noise_, 1.0 + noise_);
    return std::max(0.0, planned) * f(rng_);
  }

  void run(Goal& g) {
    ROS_INFO("%s: action %d accepted", prefix_.c_str(), g.action_id);
    if (apply_effects_) apply(g, start_add_, start_del_);
    feedback(g, rosplan_dispatch_msgs::ActionFeedback::ACTION_ENABLED);
    std::string why;
    auto door = g.bindings.find(door_key_);
    if (door == g.bindings.end() || door->second.empty()) {
      why = "no door parameter '" + door_key_ + "'";
    } else {
      double duration = sampleDuration(g.duration);
      if (opens_) {
        why = setDoor(door->second);
        if (why.empty() && !wait(g, duration)) why = "cancelled";
      } else {
        if (!wait(g, duration)) why = "cancelled";
        else why = setDoor(door->second);
      }
    }
    if (why.empty() && g.cancelled) why = "cancelled";
    if (why.empty()) {
      if (apply_effects_) apply(g, end_add_, end_del_);
      feedback(g, rosplan_dispatch_msgs::ActionFeedback::ACTION_SUCCEEDED_TO_GOAL_STATE);
      ROS_INFO("%s: action %d succeeded", prefix_.c_str(), g.action_id);
    } else {
      if (apply_effects_) apply(g, start_del_, start_add_);  // roll back: nothing happened
      feedback(g, rosplan_dispatch_msgs::ActionFeedback::ACTION_FAILED, why);
      ROS_WARN("%s: action %d failed: %s", prefix_.c_str(), g.action_id, why.c_str());
    }
  }

  ros::NodeHandle nh_, pnh_;
  std::string robot_, action_, robot_key_, door_key_, kb_, prefix_;
  bool apply_effects_ = true, opens_ = true;
  double noise_ = 0.0;
  std::mt19937 rng_;
  std::mutex rng_mutex_, op_mutex_, run_mutex_;
  std::vector<std::string> door_services_;
  bool have_op_ = false;
  std::vector<std::string> op_params_;
  std::vector<Formula> start_add_, start_del_, end_add_, end_del_;
  std::map<std::string, std::vector<std::string>> predicate_keys_;
  std::map<std::pair<int, int>, std::shared_ptr<Goal>> running_;
  ros::Publisher feedback_pub_;
  ros::Subscriber dispatch_sub_;
};

}  // namespace

namespace {

// The host roscpp advertises (from __hostname, __ip, ROS_HOSTNAME or ROS_IP) is local: bind
// the loopback only, as rospy's get_bind_address does.
bool local_host_only() {
  static const bool local = [] {
    const std::string& host = ros::network::getHost();
    return host == "localhost" || host.rfind("127.", 0) == 0 || host == "::1";
  }();
  return local;
}

}  // namespace

extern "C" int bind(int fd, const struct sockaddr* address, socklen_t length) {
  using Bind = int (*)(int, const struct sockaddr*, socklen_t);
  static const Bind real_bind = reinterpret_cast<Bind>(dlsym(RTLD_NEXT, "bind"));
  if (address != nullptr && local_host_only()) {
    if (address->sa_family == AF_INET && length >= sizeof(sockaddr_in)) {
      sockaddr_in local = *reinterpret_cast<const sockaddr_in*>(address);
      if (local.sin_addr.s_addr == htonl(INADDR_ANY)) {
        local.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        return real_bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof(local));
      }
    } else if (address->sa_family == AF_INET6 && length >= sizeof(sockaddr_in6)) {
      sockaddr_in6 local = *reinterpret_cast<const sockaddr_in6*>(address);
      if (IN6_IS_ADDR_UNSPECIFIED(&local.sin6_addr)) {
        local.sin6_addr = in6addr_loopback;
        return real_bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof(local));
      }
    }
  }
  return real_bind(fd, address, length);
}

int main(int argc, char** argv) {
  ros::init(argc, argv, "door_interface_cpp");
  try {
    DoorInterface node;
    ros::AsyncSpinner spinner(2);   // one thread fetching operator details cannot stall dispatch
    spinner.start();
    ros::waitForShutdown();
  } catch (const std::exception& e) {
    ROS_FATAL("door_interface_cpp: %s", e.what());
    return 1;
  }
  return 0;
}
