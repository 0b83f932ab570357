"""Layer 5, policies as things to load and ship: every source a command takes (`sources`: a run
folder, a policy folder, `pretrained`, `guide`), the policy folder a run is exported to
(`export`), and the controller formats for deployment (`formats`: ONNX, TorchScript)."""
