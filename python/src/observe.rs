//! The low-level observation of a herding env, written into a caller's buffer: the dog,
//! the goal centre and every sheep, each position divided by L (so in [0, 1]²):
//! `[x_β, y_β, x_G, y_G, x_1, y_1, …, x_N, y_N] / L`.

use shepherd_sim::herding::HerdingEnv;

/// The observation's length for `n` sheep.
pub fn observation_len(n: usize) -> usize {
    4 + 2 * n
}

/// Writes the observation of `env` into `out` (of [`observation_len`]).
pub fn write_positions(env: &HerdingEnv, out: &mut [f64]) {
    let side = env.params.side;
    let (dog, goal) = (env.world.dog, env.goal.centre);
    out[0] = dog.x / side;
    out[1] = dog.y / side;
    out[2] = goal.x / side;
    out[3] = goal.y / side;
    for (slot, p) in out[4..].chunks_exact_mut(2).zip(&env.world.sheep) {
        slot[0] = p.x / side;
        slot[1] = p.y / side;
    }
}
