"""The stacked layers the networks are built of: each member is an independent nn.Linear."""

import pytest
import torch
from erlap_learner.policies import StackedLinear


@pytest.mark.parametrize('out_features', [1, 3])
def test_a_stacked_layer_computes_each_member_s_affine_map_and_its_gradients(out_features):
    torch.manual_seed(0)
    layer = StackedLinear(2, 5, out_features)
    x = torch.randn(2, 7, 5, requires_grad=True)
    y = layer(x)
    expected = torch.stack([x[k] @ layer.weight[k] + layer.bias[k] for k in range(2)])
    assert y.shape == (2, 7, out_features) and torch.allclose(y, expected, atol=1e-6)
    upstream = torch.randn_like(y)
    grads = torch.autograd.grad(y, (x, layer.weight, layer.bias), upstream)
    reference = torch.autograd.grad(expected, (x, layer.weight, layer.bias), upstream)
    for got, want in zip(grads, reference):
        assert torch.allclose(got, want, atol=1e-5)
