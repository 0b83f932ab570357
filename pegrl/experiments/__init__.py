"""Layer 7, experiments made of many runs: the paper's ablation matrix (`ablations`), one recipe
on several seeds (`seeds`) and wandb sweeps (`sweeps`)."""
