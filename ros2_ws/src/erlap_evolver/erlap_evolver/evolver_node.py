"""evolver: declared now so `ros2 run erlap_evolver evolver` resolves; its behaviour lands with its own issue."""

import sys

import rclpy
from rclpy.node import Node


class EvolverNode(Node):
    def __init__(self):
        super().__init__('evolver')


def main(args=None):
    rclpy.init(args=args)
    node = EvolverNode()
    node.get_logger().error('evolver is not implemented yet in this version of ERLAP')
    node.destroy_node()
    rclpy.try_shutdown()
    sys.exit(1)


if __name__ == '__main__':
    main()
