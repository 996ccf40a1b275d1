#!/usr/bin/python3
"""Writes the tiny ONNX fixture models of the multi-class segmentation tests
(tests/segment/test_learned.cpp) next to this script. The outputs are
committed; run this again only to change them:

    /usr/bin/python3 tests/data/make_onnx_fixtures.py

Needs Debian's python3-onnx (and numpy), no torch. Opset 10, IR 7: what
OpenCV 4.6's ONNX importer reads. Every model has the input 1x3x120x160 of
the `learned` backend's contract (RGB, x' = (x - 127.5) / 127.5).

  seg4.onnx       1x1 convolution to 4 logits {other, floor, wall, ceiling}
                  = {0, 4 R', 4 G', 4 B'}: pure red is floor, green wall,
                  blue ceiling, black (R' = G' = B' = -1) other; the
                  probabilities are a softmax a test can compute by hand.
  seg4_pool4.onnx the same followed by a 4x4 average pool (stride 4): a
                  1x4x30x40 output, coarse enough that bilinear upsampling
                  misplaces an edge by pixels and guided upsampling must not.
  seg2.onnx       1x1 convolution to 2 channels {4 (R' - B'), 4 (B' - R')}:
                  too few for the learned backend's 4 classes.
  seg_flat.onnx   seg4 flattened to a 2-D 1 x 76800 output (not N x C x h x w).
"""
import os

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

H, W = 120, 160
OPSET = 10


def conv_weights(rows):
    w = np.array(rows, dtype=np.float32).reshape(len(rows), 3, 1, 1)
    return numpy_helper.from_array(w, "w"), numpy_helper.from_array(np.zeros(len(rows), np.float32), "b")


def save(name, rows, tail_nodes, out_shape, out_dir):
    w, b = conv_weights(rows)
    nodes = [helper.make_node("Conv", ["input", "w", "b"], ["conv"], kernel_shape=[1, 1])] + tail_nodes
    graph = helper.make_graph(
        nodes,
        name,
        [helper.make_tensor_value_info("input", TensorProto.FLOAT, [1, 3, H, W])],
        [helper.make_tensor_value_info("output", TensorProto.FLOAT, out_shape)],
        initializer=[w, b],
    )
    m = helper.make_model(graph, producer_name="popslam-make_onnx_fixtures", opset_imports=[helper.make_opsetid("", OPSET)])
    m.ir_version = 7
    onnx.checker.check_model(m)
    onnx.save(m, os.path.join(out_dir, name + ".onnx"))


def main():
    out = os.path.dirname(os.path.abspath(__file__))
    four = [[0, 0, 0], [4, 0, 0], [0, 4, 0], [0, 0, 4]]
    rename = lambda src: [helper.make_node("Identity", [src], ["output"])]
    save("seg4", four, rename("conv"), [1, 4, H, W], out)
    pool = [helper.make_node("AveragePool", ["conv"], ["pool"], kernel_shape=[4, 4], strides=[4, 4])]
    save("seg4_pool4", four, pool + rename("pool"), [1, 4, H // 4, W // 4], out)
    save("seg2", [[4, 0, -4], [-4, 0, 4]], rename("conv"), [1, 2, H, W], out)
    flat = [helper.make_node("Flatten", ["conv"], ["output"], axis=1)]
    save("seg_flat", four, flat, [1, 4 * H * W], out)


if __name__ == "__main__":
    main()
