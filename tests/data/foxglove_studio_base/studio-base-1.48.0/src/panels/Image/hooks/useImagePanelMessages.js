// This Source Code Form is subject to the terms of the Mozilla Public
// License, v2.0. If a copy of the MPL was not distributed with this
// file, You can obtain one at http://mozilla.org/MPL/2.0/
import { useState } from "react";
import { useUpdateEffect } from "react-use";
import { createStore, useStore } from "zustand";
import { AVLTree } from "@foxglove/avl";
import { useShallowMemo } from "@foxglove/hooks";
import { compare as compareTime } from "@foxglove/rostime";
import { normalizeCameraInfo } from "./normalizeCameraInfo";
import { synchronizedAddMessages } from "./synchronizedAddMessages";
import { normalizeAnnotations } from "../lib/normalizeAnnotations";
import { normalizeImageMessage } from "../lib/normalizeMessage";
const selectPublicState = (state) => ({
    actions: state.actions,
    image: state.image,
    cameraInfo: state.cameraInfo,
    annotations: [].concat(...state.annotationsByTopic.values()),
});
export const ANNOTATION_DATATYPES = [
    // Single marker
    "visualization_msgs/ImageMarker",
    "visualization_msgs/msg/ImageMarker",
    "ros.visualization_msgs.ImageMarker",
    // Marker arrays
    "foxglove_msgs/ImageMarkerArray",
    "foxglove_msgs/msg/ImageMarkerArray",
    "studio_msgs/ImageMarkerArray",
    "studio_msgs/msg/ImageMarkerArray",
    "visualization_msgs/ImageMarkerArray",
    "visualization_msgs/msg/ImageMarkerArray",
    "ros.visualization_msgs.ImageMarkerArray",
    // backwards compat with webviz
    "webviz_msgs/ImageMarkerArray",
    // foxglove
    "foxglove_msgs/ImageAnnotations",
    "foxglove_msgs/msg/ImageAnnotations",
    "foxglove.ImageAnnotations",
];
function addMessages(state, messageEvents) {
    if (state.synchronize && state.annotationTopics.length > 0) {
        return synchronizedAddMessages(state, messageEvents);
    }
    let newState;
    for (const event of messageEvents) {
        // We have to check `event.topic` in all cases because we may occasionally receive messages on
        // topics that we have already unsubscribed from with context.subscribe().
        // <https://github.com/foxglove/studio/issues/5479>
        const normalizedCameraInfo = event.topic === state.cameraInfoTopic
            ? normalizeCameraInfo(event.message, event.schemaName)
            : undefined;
        const normalizedImage = event.topic === state.imageTopic
            ? normalizeImageMessage(event.message, event.schemaName)
            : undefined;
        const normalizedAnnotations = state.annotationTopics.includes(event.topic)
            ? normalizeAnnotations(event.message, event.schemaName)
            : undefined;
        if (!normalizedCameraInfo && !normalizedImage && !normalizedAnnotations) {
            continue;
        }
        if (!newState) {
            newState = {
                image: state.image,
                cameraInfo: state.cameraInfo,
                annotationsByTopic: new Map(state.annotationsByTopic),
            };
        }
        if (normalizedCameraInfo) {
            newState.cameraInfo = normalizedCameraInfo;
        }
        if (normalizedImage) {
            newState.image = normalizedImage;
        }
        if (normalizedAnnotations) {
            newState.annotationsByTopic.set(event.topic, normalizedAnnotations);
        }
    }
    return newState ?? state;
}
export function useImagePanelMessages(params) {
    const [store] = useState(() => createStore((set) => ({
        imageTopic: params.imageTopic,
        cameraInfoTopic: params.cameraInfoTopic,
        annotationTopics: params.annotationTopics,
        synchronize: params.synchronize,
        image: undefined,
        cameraInfo: undefined,
        annotationsByTopic: new Map(),
        tree: new AVLTree(compareTime),
        actions: {
            setParams(newParams) {
                set((prevState) => {
                    // Optimize for the common case of toggling annotations on/off while the synchronize
                    // setting is disabled. As long as the image and camera info topics are the same, we can
                    // keep the existing image and need only rebuild the annotationsByTopic.
                    const synchronizeDisabled = !prevState.synchronize && !newParams.synchronize;
                    if (synchronizeDisabled &&
                        prevState.imageTopic === newParams.imageTopic &&
                        prevState.cameraInfoTopic === newParams.cameraInfoTopic) {
                        if (prevState.annotationTopics === newParams.annotationTopics) {
                            return newParams;
                        }
                        const newAnnotationsByTopic = new Map();
                        for (const topic of newParams.annotationTopics) {
                            const annotation = prevState.annotationsByTopic.get(topic);
                            if (annotation) {
                                newAnnotationsByTopic.set(topic, annotation);
                            }
                        }
                        return {
                            annotationsByTopic: newAnnotationsByTopic,
                            ...newParams,
                        };
                    }
                    // Otherwise, simply clear the image and any annotations when settings
                    // change. More precise/intelligent/complicated logic could be written to keep the image
                    // hidden if a new annotation is enabled but a synchronized set is not available, and
                    // similarly to show the image if an annotation being disabled results in a synchronized
                    // set being available. For now, we just clear everything.
                    return {
                        image: undefined,
                        cameraInfo: undefined,
                        annotationsByTopic: new Map(),
                        tree: new AVLTree(compareTime),
                        ...newParams,
                    };
                });
            },
            clear() {
                set({
                    image: undefined,
                    cameraInfo: undefined,
                    annotationsByTopic: new Map(),
                    tree: new AVLTree(compareTime),
                });
            },
            setCurrentFrame(currentFrame) {
                set((old) => addMessages(old, currentFrame));
            },
        },
    })));
    const memoizedParams = useShallowMemo(params);
    useUpdateEffect(() => {
        store.getState().actions.setParams(memoizedParams);
    }, [memoizedParams]);
    return useStore(store, selectPublicState);
}
