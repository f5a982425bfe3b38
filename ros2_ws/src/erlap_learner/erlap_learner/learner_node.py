"""learner: declared now so `ros2 run erlap_learner learner` resolves; its behaviour lands with its own issue."""

import sys

import rclpy
from rclpy.node import Node


class LearnerNode(Node):
    def __init__(self):
        super().__init__('learner')


def main(args=None):
    rclpy.init(args=args)
    node = LearnerNode()
    node.get_logger().error('learner is not implemented yet in this version of ERLAP')
    node.destroy_node()
    rclpy.try_shutdown()
    sys.exit(1)


if __name__ == '__main__':
    main()
