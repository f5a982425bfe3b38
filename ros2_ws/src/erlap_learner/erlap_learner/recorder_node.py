"""recorder: declared now so `ros2 run erlap_learner recorder` resolves; its behaviour lands with its own issue."""

import sys

import rclpy
from rclpy.node import Node


class RecorderNode(Node):
    def __init__(self):
        super().__init__('recorder')


def main(args=None):
    rclpy.init(args=args)
    node = RecorderNode()
    node.get_logger().error('recorder is not implemented yet in this version of ERLAP')
    node.destroy_node()
    rclpy.try_shutdown()
    sys.exit(1)


if __name__ == '__main__':
    main()
