/*
 * stream.c: a take streamed through the motionstyle C ABI frame by frame, as a game engine would feed its
 * locomotion controller's poses, and the stream's failures.
 *
 *   stream MODEL.json IN.bvh STYLE
 *
 * Loads the model and the take, streams every frame into STYLE (push one frame, pull every ready one), changes
 * the intensity halfway with a crossfade, ends the input and pulls the rest; prints the frames in and out, the
 * latency and the playback-rate hint. The model is freed before the stream ends (the stream holds its own
 * reference). Writes no file. Exits 0 when every check holds, 1 otherwise (ci.sh runs it under valgrind).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "motionstyle.h"

static int failures = 0;

static void check(int ok, const char *what) {
    if (!ok) {
        fprintf(stderr, "FAILED: %s (last error: %s)\n", what, ms_last_error());
        failures++;
    }
}

/* An error message must be set and mention `needle`. */
static void check_error(const char *what, const char *needle) {
    const char *message = ms_last_error();
    printf("  %-40s -> %s\n", what, message);
    check(message != NULL && strstr(message, needle) != NULL, what);
}

/* Pulls every ready frame into out; returns how many, or -1 after an error. */
static long pull_ready(MsStream *stream, double *out, size_t channels) {
    long pulled = 0;
    for (;;) {
        int r = ms_stream_pull(stream, out, channels);
        if (r == 0) return pulled;
        if (r < 0) return -1;
        pulled++;
    }
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s MODEL.json IN.bvh STYLE\n", argv[0]);
        return 2;
    }
    const char *model_path = argv[1], *in_path = argv[2], *style = argv[3];

    MsModel *model = ms_model_load(model_path);
    if (model == NULL) {
        fprintf(stderr, "%s: %s\n", model_path, ms_last_error());
        return 1;
    }
    size_t channels = ms_model_channels(model);
    MsClip *clip = ms_clip_load(in_path);
    if (clip == NULL) {
        fprintf(stderr, "%s: %s\n", in_path, ms_last_error());
        ms_model_free(model);
        return 1;
    }
    size_t frames = ms_clip_frames(clip);
    check(ms_clip_channels(clip) == channels, "the take has the model's channels");

    printf("error paths:\n");
    check(ms_stream_new(model, "no-such-style", 1.0) == NULL, "unknown style");
    check_error("ms_stream_new(unknown style)", "unknown style `no-such-style`");
    check(ms_stream_new(NULL, style, 1.0) == NULL, "NULL model");
    check_error("ms_stream_new(NULL model)", "`model` is NULL");
    check(ms_stream_new(model, style, -1.0) == NULL, "negative intensity");
    check_error("ms_stream_new(intensity -1)", "intensity");

    MsStream *stream = ms_stream_new(model, style, 1.0);
    if (stream == NULL) {
        fprintf(stderr, "ms_stream_new: %s\n", ms_last_error());
        ms_clip_free(clip);
        ms_model_free(model);
        return 1;
    }
    /* The stream holds its own reference: the model may go now. */
    ms_model_free(model);
    model = NULL;
    /* The character's own bone offsets (here the take's), so that its foot strikes are found where they are. */
    check(ms_stream_set_skeleton(stream, clip) == MS_OK, "the take's skeleton");

    double *out = malloc(channels * sizeof *out);
    if (out == NULL) {
        ms_stream_free(stream);
        ms_clip_free(clip);
        return 1;
    }
    const double *first = ms_clip_frame(clip, 0);
    check(first != NULL, "frame 0 exists");
    if (first != NULL) {
        check(ms_stream_push(stream, first, channels - 1) == MS_ERR_ARGUMENT, "a short frame");
        check_error("ms_stream_push(len - 1)", "`len` is");
        check(ms_stream_push(stream, NULL, channels) == MS_ERR_NULL, "NULL frame");
        check_error("ms_stream_push(NULL frame)", "`frame` is NULL");
    }
    check(ms_stream_pull(stream, out, channels + 1) == MS_ERR_ARGUMENT, "a long output buffer");
    check_error("ms_stream_pull(len + 1)", "`len` is");
    check(ms_stream_push(NULL, out, channels) == MS_ERR_NULL, "NULL stream");
    check_error("ms_stream_push(NULL stream)", "`stream` is NULL");
    check(ms_stream_set_style(stream, "no-such-style", 1.0, 0.5) == MS_ERR_UNKNOWN_STYLE, "unknown new style");
    check_error("ms_stream_set_style(unknown style)", "unknown style `no-such-style`");

    long pulled = 0, pushed = 0;
    for (size_t f = 0; f < frames; f++) {
        const double *frame = ms_clip_frame(clip, f);
        if (frame == NULL || ms_stream_push(stream, frame, channels) != MS_OK) {
            check(0, "push");
            break;
        }
        pushed++;
        long n = pull_ready(stream, out, channels);
        check(n >= 0, "pull");
        if (n < 0) break;
        pulled += n;
        if (f == frames / 2) {
            printf("frame %zu: %ld frames out so far; intensity 1 -> 0.5 over 0.5 s\n", f, pulled);
            check(ms_stream_set_style(stream, style, 0.5, 0.5) == MS_OK, "set_style mid-stream");
        }
    }
    check(ms_stream_finish(stream) == MS_OK, "finish");
    long rest = pull_ready(stream, out, channels);
    check(rest >= 0, "pull after finish");
    if (rest > 0) pulled += rest;
    size_t latency = ms_stream_latency_frames(stream);
    printf("streamed %s into %s: %ld frames in, %ld out, latency %zu frames, playback rate %.3f\n", in_path, style,
           pushed, pulled, latency, ms_stream_playback_rate(stream));
    check(pushed == (long)frames && pulled == pushed, "every frame comes out");
    check(latency > 0 && latency < frames, "a latency of some frames");
    check(ms_stream_push(stream, out, channels) == MS_ERR_ARGUMENT, "push after finish");
    check_error("ms_stream_push(after finish)", "finished");

    ms_stream_free(stream);
    ms_stream_free(NULL);
    free(out);
    ms_clip_free(clip);
    if (failures != 0) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("all checks passed\n");
    return 0;
}
