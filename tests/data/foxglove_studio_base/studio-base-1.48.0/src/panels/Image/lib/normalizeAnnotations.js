// This Source Code Form is subject to the terms of the Mozilla Public
// License, v2.0. If a copy of the MPL was not distributed with this
// file, You can obtain one at http://mozilla.org/MPL/2.0/
import { filterMap } from "@foxglove/den/collection";
import { fromNanoSec } from "@foxglove/rostime";
import { PointsAnnotationType } from "@foxglove/schemas";
import { ImageMarkerType, } from "../../../types/Messages";
import { mightActuallyBePartial } from "../../../util/mightActuallyBePartial";
function foxglovePointTypeToStyle(type) {
    switch (type) {
        case PointsAnnotationType.UNKNOWN:
        case PointsAnnotationType.POINTS:
            return "points";
        case PointsAnnotationType.LINE_LOOP:
            return "polygon";
        case PointsAnnotationType.LINE_STRIP:
            return "line_strip";
        case PointsAnnotationType.LINE_LIST:
            return "line_list";
    }
    return undefined;
}
function normalizeFoxgloveImageAnnotations(message) {
    if (!message.circles && !message.points) {
        return undefined;
    }
    if (message.circles?.length === 0 && message.points?.length === 0) {
        return undefined;
    }
    const annotations = [];
    for (const circle of message.circles ?? []) {
        const stamp = typeof circle.timestamp === "bigint" ? fromNanoSec(circle.timestamp) : circle.timestamp;
        annotations.push({
            type: "circle",
            stamp,
            fillColor: circle.fill_color,
            outlineColor: circle.outline_color,
            radius: circle.diameter / 2.0,
            thickness: circle.thickness,
            position: circle.position,
        });
    }
    for (const point of message.points ?? []) {
        const style = foxglovePointTypeToStyle(point.type);
        if (!style) {
            continue;
        }
        const stamp = typeof point.timestamp === "bigint" ? fromNanoSec(point.timestamp) : point.timestamp;
        annotations.push({
            type: "points",
            stamp,
            style,
            points: point.points,
            outlineColors: point.outline_colors,
            outlineColor: mightActuallyBePartial(point).outline_color ?? { r: 1, g: 1, b: 1, a: 1 },
            thickness: mightActuallyBePartial(point).thickness ?? 1,
            fillColor: point.fill_color,
        });
    }
    return annotations;
}
function normalizeRosImageMarkerArray(message) {
    return filterMap(message.markers, (marker) => normalizeRosImageMarker(marker));
}
function imageMarkerTypeToStyle(type) {
    switch (type) {
        case ImageMarkerType.LINE_LIST:
            return "line_list";
        case ImageMarkerType.LINE_STRIP:
            return "line_strip";
        case ImageMarkerType.POINTS:
            return "points";
        case ImageMarkerType.POLYGON:
            return "polygon";
    }
}
function normalizeRosImageMarker(message) {
    switch (message.type) {
        case ImageMarkerType.CIRCLE:
            return {
                type: "circle",
                stamp: message.header.stamp,
                fillColor: message.filled ? message.fill_color : undefined,
                outlineColor: message.outline_color,
                radius: message.scale,
                thickness: 1.0,
                position: message.position,
            };
        case ImageMarkerType.TEXT:
            return {
                type: "text",
                stamp: message.header.stamp,
                position: message.position,
                text: message.text?.data ?? "",
                textColor: message.outline_color,
                backgroundColor: message.filled ? message.fill_color : undefined,
                fontSize: message.scale * 12,
                padding: 4 * message.scale,
            };
        case ImageMarkerType.POINTS:
            return {
                type: "points",
                stamp: message.header.stamp,
                style: "points",
                points: message.points,
                outlineColors: message.outline_colors,
                outlineColor: message.outline_color,
                thickness: message.scale,
                fillColor: message.fill_color,
            };
        case ImageMarkerType.LINE_LIST:
        case ImageMarkerType.LINE_STRIP:
        case ImageMarkerType.POLYGON: {
            const style = imageMarkerTypeToStyle(message.type);
            return {
                type: "points",
                stamp: message.header.stamp,
                style,
                points: message.points,
                outlineColors: message.outline_colors,
                outlineColor: message.outline_color,
                thickness: message.scale,
                fillColor: message.filled ? message.fill_color : undefined,
            };
        }
    }
    return undefined;
}
function toPOD(message) {
    return "toJSON" in message
        ? message.toJSON()
        : message;
}
function normalizeAnnotations(maybeLazyMessage, datatype) {
    // The panel may send the annotations to a web worker, for this we need
    const message = toPOD(maybeLazyMessage);
    switch (datatype) {
        // single marker
        case "visualization_msgs/ImageMarker":
        case "visualization_msgs/msg/ImageMarker":
        case "ros.visualization_msgs.ImageMarker": {
            const normalized = normalizeRosImageMarker(message);
            if (normalized) {
                return [normalized];
            }
            break;
        }
        // marker arrays
        case "foxglove_msgs/ImageMarkerArray":
        case "foxglove_msgs/msg/ImageMarkerArray":
        case "studio_msgs/ImageMarkerArray":
        case "studio_msgs/msg/ImageMarkerArray":
        case "visualization_msgs/ImageMarkerArray":
        case "visualization_msgs/msg/ImageMarkerArray":
        case "ros.visualization_msgs.ImageMarkerArray":
            return normalizeRosImageMarkerArray(message);
        // backwards compat with webviz
        case "webviz_msgs/ImageMarkerArray":
            break;
        // foxglove
        case "foxglove_msgs/ImageAnnotations":
        case "foxglove_msgs/msg/ImageAnnotations":
        case "foxglove.ImageAnnotations": {
            return normalizeFoxgloveImageAnnotations(message);
        }
    }
    return undefined;
}
export { normalizeAnnotations };
