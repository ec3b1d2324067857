// clicked_goal_relay: goals from rviz's Publish Point tool. Each geometry_msgs/PointStamped on clicked_point (a
// point on a surface in rviz's fixed frame, stamped when clicked) goes unchanged to kt/goal, where
// kt_inverse_node's goal policy takes it like any other goal (tf to its base frame, the distance bound, a
// kt/ik_result). Both names are relative: started in a limb's namespace it serves that limb's rviz
// (launch/rviz.launch clicked_goals:=true).
#include <geometry_msgs/PointStamped.h>
#include <ros/ros.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, "clicked_goal_relay");
  ros::NodeHandle nh;
  const ros::Publisher goal_pub = nh.advertise<geometry_msgs::PointStamped>("kt/goal", 10);
  const ros::Subscriber clicked_sub = nh.subscribe<geometry_msgs::PointStamped>(
      "clicked_point", 10, [&goal_pub](const geometry_msgs::PointStamped::ConstPtr& msg) {
        ROS_INFO("clicked_goal_relay: goal (%.4f, %.4f, %.4f) m in '%s' to %s", msg->point.x, msg->point.y,
                 msg->point.z, msg->header.frame_id.c_str(), goal_pub.getTopic().c_str());
        goal_pub.publish(msg);
      });
  ROS_INFO("clicked_goal_relay: %s -> %s", clicked_sub.getTopic().c_str(), goal_pub.getTopic().c_str());
  ros::spin();
  return 0;
}
