"""Watching the worlds: Gymnasium rendering, RecordVideo, and videos of a trained policy."""

import gymnasium as gym
import mujoco
import numpy as np
import pandas as pd
import pytest
from gymnasium.wrappers import RecordVideo
from PIL import Image

import envs  # noqa: F401  (registers the Gymnasium ids)
from nfac.cli.train import compose_train
from nfac.cli.video import main as nfac_video
from nfac.engine.population import PopulationRun
from nfac.store.policy import FILE, PolicyError, load, save

IDS = ["nfac/Acrobot-v0", "nfac/Cartpole-v0"]


@pytest.fixture(scope="module")
def gl():
    """Skip (with the reason) where no GL context can be made, e.g. no libEGL installed."""
    try:
        mujoco.GLContext(16, 16).free()
    except Exception as e:
        pytest.skip(f"no OpenGL context for MuJoCo ({e}); see docs/rendering.md")


@pytest.mark.parametrize("env_id", IDS)
def test_rgb_array_frames_show_the_world_moving(gl, env_id):
    env = gym.make(env_id, render_mode="rgb_array", width=160, height=120)
    assert "rgb_array" in env.metadata["render_modes"] and env.metadata["render_fps"] == 100
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (120, 160, 3) and first.dtype == np.uint8
    assert first.std() > 5  # a lit scene with a floor and coloured bodies, not a black frame
    for _ in range(40):
        _, _, term, trunc, _ = env.step(np.array([1.0]))
        if term or trunc:
            break
    moved = env.render()
    assert np.abs(moved.astype(int) - first.astype(int)).sum() > 0  # the bodies moved on screen
    env.close()


def test_render_mode_is_checked():
    with pytest.raises(ValueError, match="unknown render_mode 'ascii'"):
        envs.NfacEnv("acrobot", render_mode="ascii")
    if "human" not in envs.NfacEnv.metadata["render_modes"]:  # headless: say so, do not abort
        with pytest.raises(ValueError, match="needs a display"):
            envs.NfacEnv("acrobot", render_mode="human")


def test_record_video_writes_an_episode(gl, tmp_path):
    env = gym.make(IDS[1], render_mode="rgb_array", width=96, height=64)
    env = RecordVideo(env, str(tmp_path / "videos"), episode_trigger=lambda e: e == 0)
    env.reset(seed=1)
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(np.array([0.5]))
        done = term or trunc
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A tiny CACLA run on Cartpole with its policy file, as nfac-train writes it."""
    cfg, _ = compose_train(["env=cartpole", "agent=cacla", "population=3", "episodes=3"])
    run = PopulationRun(cfg)
    df = run.run()
    out = tmp_path_factory.mktemp("run")
    df.to_parquet(out / "results.parquet")
    assert save(out / FILE, run.agent, cfg, run.seeds)
    return run, out


def test_policy_file_rebuilds_each_seeds_actor(trained):
    run, out = trained
    policy = load(out)
    assert (policy.agent, policy.world) == ("cacla", "cartpole")
    np.testing.assert_array_equal(policy.seeds, [0, 1, 2])
    obs = np.random.default_rng(0).normal(size=(3, 4))
    u, _ = run.agent.act(np.arange(3), obs)
    for p, seed in enumerate(policy.seeds):
        np.testing.assert_allclose(policy.act(int(seed), obs[p]), [u[p]], rtol=0, atol=1e-12)
    with pytest.raises(PolicyError, match="seed 7 is not in this run"):
        policy.row(7)


def test_policy_files_never_unpickle(tmp_path):
    np.savez(tmp_path / FILE, format=np.int64(1), agent=np.array([{"x": 1}], dtype=object))
    with pytest.raises(PolicyError, match="not a readable policy file"):
        load(tmp_path)
    with pytest.raises(PolicyError, match="no policy.npz"):
        load(tmp_path / "elsewhere")


def test_random_agent_has_no_policy(tmp_path):
    cfg, _ = compose_train(["env=cartpole", "agent=random", "population=1", "episodes=1"])
    run = PopulationRun(cfg)
    assert not save(tmp_path / FILE, run.agent, cfg, run.seeds)
    assert not (tmp_path / FILE).exists()


def test_nfac_video_writes_gif_and_filmstrip(gl, trained, tmp_path, capsys):
    _, run_dir = trained
    gif = tmp_path / "best.gif"
    nfac_video([str(run_dir), "-o", str(gif), "--size", "80x60", "--every", "2"])
    said = capsys.readouterr().out
    assert "cacla on cartpole, seed" in said
    with Image.open(gif) as im:
        assert im.size == (80, 60) and im.n_frames > 2
    strip = tmp_path / "strip.png"
    nfac_video([str(run_dir), "--seed", "2", "-o", str(strip), "--size", "80x60", "--frames", "3"])
    with Image.open(strip) as im:
        assert im.size == (3 * 80 + 2 * 4, 60)
    last = pd.read_parquet(run_dir / "results.parquet").query("seed == 2").iloc[-1]
    assert (
        f"in training (exploring), seed 2 ended at episode {last.episode} with {last.steps} "
        f"steps, best so far {last.best}; the video plays the final actor greedily"
    ) in capsys.readouterr().out


@pytest.mark.parametrize(
    "args,message",
    [
        (["-o", "x.avi"], "unknown output format '.avi'"),
        (["-o", "x.gif", "--seed", "99"], "seed 99 is not in this run"),
        (["-o", "x.gif", "--size", "big"], "invalid --size 'big'"),
    ],
)
def test_nfac_video_bad_input_is_one_line(trained, tmp_path, capsys, args, message):
    _, run_dir = trained
    with pytest.raises(SystemExit) as exit_:
        nfac_video([str(run_dir), *[str(tmp_path / a) if a.endswith(".gif") else a for a in args]])
    err = capsys.readouterr().err.strip().splitlines()
    assert exit_.value.code == 2 and len(err) == 1 and message in err[0], err


@pytest.mark.parametrize("env_id", IDS)
def test_env_checker_passes_with_rendering(gl, env_id):
    from gymnasium.utils.env_checker import check_env

    check_env(gym.make(env_id, render_mode="rgb_array", width=64, height=48).unwrapped)


def test_nfac_video_checks_its_output_before_rendering(trained, monkeypatch, capsys):
    """A read-only output (/proc refuses new files even to root) is refused in one line before
    the episode is rendered, not with a traceback after it."""
    import nfac.cli.video as video

    _, run_dir = trained

    def render(*args):
        raise AssertionError("rendered although the output cannot be written")

    monkeypatch.setattr(video, "play", render)
    with pytest.raises(SystemExit) as exit_:
        nfac_video([str(run_dir), "-o", "/proc/nfac-video/v.gif"])
    err = capsys.readouterr().err.strip().splitlines()
    assert exit_.value.code == 2 and len(err) == 1, err
    assert err[0].startswith("nfac-video: error: ") and "cannot write in /proc" in err[0]
    assert "choose another -o" in err[0]


@pytest.fixture(scope="module")
def campaign_dir(tmp_path_factory):
    """A tiny campaign of CACLA and random on Cartpole, CACLA's seeds in two chunks."""
    from nfac.campaign import Campaign, run_campaign
    from nfac.config import from_dict

    runs = [compose_train(["env=cartpole", "agent=cacla", "population=3", "episodes=3"])[1]]
    runs.append(compose_train(["env=cartpole", "agent=random", "population=3", "episodes=3"])[1])
    campaign = Campaign.of("v", [from_dict(r) for r in runs], chunk_size=2)
    out = tmp_path_factory.mktemp("campaign")
    assert run_campaign(campaign, out, backend_name="sequential", progress=False) == []
    return out


def test_a_campaign_keeps_each_chunks_final_actors(campaign_dir):
    policies = campaign_dir / "policies"
    assert sorted(p.name for p in policies.iterdir()) == [
        "cacla-cartpole-000-001.npz",
        "cacla-cartpole-002-002.npz",
    ]  # the random agent has none
    # the actors are the ones the same seeds reach in one uninterrupted population
    cfg, _ = compose_train(["env=cartpole", "agent=cacla", "population=3", "episodes=3"])
    run = PopulationRun(cfg)
    run.run()
    theta = run.agent.theta_actor.detach().numpy()
    for name, rows in (("cacla-cartpole-000-001.npz", [0, 1]), ("cacla-cartpole-002-002.npz", [2])):
        part = load(policies / name)
        np.testing.assert_array_equal(part.seeds, rows)
        np.testing.assert_array_equal(part.theta, theta[rows])


def test_nfac_video_plays_a_campaigns_run(gl, campaign_dir, tmp_path, capsys):
    strip = tmp_path / "strip.png"
    args = ["run=cacla-cartpole", "-o", str(strip), "--size", "80x60", "--frames", "2"]
    nfac_video([str(campaign_dir), *args])
    assert "cacla on cartpole, seed" in capsys.readouterr().out
    with Image.open(strip) as im:
        assert im.size == (2 * 80 + 4, 60)
    nfac_video([str(campaign_dir), "--seed", "2", *args])  # a seed of the second chunk
    assert "seed 2:" in capsys.readouterr().out


@pytest.mark.parametrize(
    "pick,message",
    [
        ("run=random-cartpole", "no policy of run random-cartpole"),
        ("run=nfac-acrobot", "nfac-acrobot is not one of them"),
        ("cacla-cartpole", "give run=<agent>-<world>"),
    ],
)
def test_nfac_video_on_a_campaign_names_its_runs(campaign_dir, tmp_path, capsys, pick, message):
    with pytest.raises(SystemExit) as exit_:
        nfac_video([str(campaign_dir), pick, "-o", str(tmp_path / "x.gif")])
    err = capsys.readouterr().err.strip().splitlines()
    assert exit_.value.code == 2 and len(err) == 1 and message in err[0], err
    assert not (tmp_path / "x.gif").exists()
