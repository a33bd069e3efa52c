"""Worker processes: one BLAS thread each unless the user says otherwise; the parent keeps its own settings."""

import os
import subprocess
import sys
import textwrap


def test_workers_start_with_one_blas_thread_and_the_parent_is_untouched(tmp_path):
    # A fresh interpreter (the fork server is process-global and must be started by this check),
    # from a file: the workers import the function from the main module.
    code = textwrap.dedent("""
        import concurrent.futures as cf, os
        from mission.parallel import process_context

        def env(_=None):
            return os.environ.get("OPENBLAS_NUM_THREADS"), os.environ.get("OMP_NUM_THREADS")

        if __name__ == "__main__":
            with cf.ProcessPoolExecutor(1, mp_context=process_context([])) as pool:
                print(pool.submit(env).result(), os.environ.get("OPENBLAS_NUM_THREADS"))
    """)
    script = tmp_path / "threads.py"
    script.write_text(code)
    run = lambda extra: subprocess.run([sys.executable, str(script)], cwd=os.getcwd(), capture_output=True, text=True, timeout=120,  # noqa: E731
                                       env={**{k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}, **extra})
    plain = run({})
    assert plain.returncode == 0, plain.stderr
    assert plain.stdout.strip() == "('1', '1') None"
    chosen = run({"OPENBLAS_NUM_THREADS": "3"})
    assert chosen.stdout.strip() == "('3', '1') 3", chosen.stderr

