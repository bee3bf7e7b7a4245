import EventEmitter from "eventemitter3";
import { Immutable } from "immer";
import * as THREE from "three";
import { MessageEvent, ParameterValue, SettingsIcon, SettingsTreeNodeActionItem, Topic, VariableValue } from "@foxglove/studio";
import { LabelPool } from "@foxglove/three-text";
import { Input } from "./Input";
import { ModelCache, MeshUpAxis } from "./ModelCache";
import { PickedRenderable } from "./Picker";
import type { Renderable } from "./Renderable";
import { SceneExtension } from "./SceneExtension";
import { SettingsManager } from "./SettingsManager";
import { SharedGeometry } from "./SharedGeometry";
import { CameraState } from "./camera";
import { DetailLevel } from "./lod";
import { LayerSettingsTransform } from "./renderables/FrameAxes";
import { MeasurementTool } from "./renderables/MeasurementTool";
import { PublishClickTool, PublishClickType } from "./renderables/PublishClickTool";
import { MarkerPool } from "./renderables/markers/MarkerPool";
import { Quaternion, Vector3 } from "./ros";
import { BaseSettings, CustomLayerSettings, SelectEntry } from "./settings";
import { Pose, TransformTree } from "./transforms";
import { InterfaceMode } from "./types";
export type RendererEvents = {
    startFrame: (currentTime: bigint, renderer: Renderer) => void;
    endFrame: (currentTime: bigint, renderer: Renderer) => void;
    cameraMove: (renderer: Renderer) => void;
    renderablesClicked: (selections: PickedRenderable[], cursorCoords: {
        x: number;
        y: number;
    }, renderer: Renderer) => void;
    selectedRenderable: (selection: PickedRenderable | undefined, renderer: Renderer) => void;
    parametersChange: (parameters: ReadonlyMap<string, ParameterValue> | undefined, renderer: Renderer) => void;
    variablesChange: (variables: ReadonlyMap<string, VariableValue> | undefined, renderer: Renderer) => void;
    transformTreeUpdated: (renderer: Renderer) => void;
    settingsTreeChange: (renderer: Renderer) => void;
    configChange: (renderer: Renderer) => void;
    schemaHandlersChanged: (renderer: Renderer) => void;
    topicHandlersChanged: (renderer: Renderer) => void;
};
export type FollowMode = "follow-pose" | "follow-position" | "follow-none";
/** Legacy Image panel settings that occur at the root level */
export type LegacyImageConfig = {
    cameraTopic: string;
    enabledMarkerTopics: string[];
    synchronize: boolean;
    flipHorizontal: boolean;
    flipVertical: boolean;
    maxValue: number;
    minValue: number;
    mode: "fit" | "fill" | "other";
    pan: {
        x: number;
        y: number;
    };
    rotation: number;
    smooth: boolean;
    transformMarkers: boolean;
    zoom: number;
    zoomPercentage: number;
};
/** Settings pertaining to Image mode */
export type ImageModeConfig = {
    /** Image topic to display */
    imageTopic?: string;
    /** Topic containing CameraCalibration or CameraInfo */
    calibrationTopic?: string;
};
export type RendererConfig = {
    /** Camera settings for the currently rendering scene */
    cameraState: CameraState;
    /** Coordinate frameId of the rendering frame */
    followTf: string | undefined;
    /** Camera follow mode */
    followMode: FollowMode;
    scene: {
        /** Show rendering metrics in a DOM overlay */
        enableStats?: boolean;
        /** Background color override for the scene, sent to `glClearColor()` */
        backgroundColor?: string;
        labelScaleFactor?: number;
        /** Ignore the <up_axis> tag in COLLADA files (matching rviz behavior) */
        ignoreColladaUpAxis?: boolean;
        meshUpAxis?: MeshUpAxis;
        transforms?: {
            /** Toggles translation and rotation offset controls for frames */
            editable?: boolean;
            /** Toggles visibility of frame axis labels */
            showLabel?: boolean;
            /** Size of frame axis labels */
            labelSize?: number;
            /** Size of coordinate frame axes */
            axisScale?: number;
            /** Width of the connecting line between child and parent frames */
            lineWidth?: number;
            /** Color of the connecting line between child and parent frames */
            lineColor?: string;
            /** Enable transform preloading */
            enablePreloading?: boolean;
        };
        /** Sync camera with other 3d panels */
        syncCamera?: boolean;
        /** Toggles visibility of all topics */
        topicsVisible?: boolean;
    };
    publish: {
        /** The type of message to publish when clicking in the scene */
        type: PublishClickType;
        /** The topic on which to publish poses */
        poseTopic: string;
        /** The topic on which to publish points */
        pointTopic: string;
        /** The topic on which to publish pose estimates */
        poseEstimateTopic: string;
        /** The X standard deviation to publish with poses */
        poseEstimateXDeviation: number;
        /** The Y standard deviation to publish with poses */
        poseEstimateYDeviation: number;
        /** The theta standard deviation to publish with poses */
        poseEstimateThetaDeviation: number;
    };
    /** frameId -> settings */
    transforms: Record<string, Partial<LayerSettingsTransform> | undefined>;
    /** topicName -> settings */
    topics: Record<string, Partial<BaseSettings> | undefined>;
    /** instanceId -> settings */
    layers: Record<string, Partial<CustomLayerSettings> | undefined>;
    /** Settings pertaining to Image mode */
    imageMode: ImageModeConfig;
};
/** Callback for handling a message received on a topic */
export type MessageHandler<T = unknown> = (messageEvent: MessageEvent<T>) => void;
export type RendererSubscription<T = unknown> = {
    /** Preload the full history of topic messages as a best effort */
    preload?: boolean;
    /**
     * By default, topic subscriptions are only created when the topic visibility
     * has been toggled on by the user in the settings sidebar. Override this
     * behavior with a custom shouldSubscribe callback. This callback will be
     * called whenever the list of available topics changes or when any 3D panel
     * settings are changed.
     */
    shouldSubscribe?: (topic: string) => boolean;
    /** Callback that will be fired for each matching incoming message */
    handler: MessageHandler<T>;
};
/** Menu item entry and callback for the "Custom Layers" menu */
export type CustomLayerAction = {
    action: SettingsTreeNodeActionItem;
    handler: (instanceId: string) => void;
};
declare class InstancedLineMaterial extends THREE.LineBasicMaterial {
    constructor(...args: ConstructorParameters<typeof THREE.LineBasicMaterial>);
}
/**
 * An extensible 3D renderer attached to a `HTMLCanvasElement`,
 * `WebGLRenderingContext`, and `SettingsTree`.
 */
export declare class Renderer extends EventEmitter<RendererEvents> {
    readonly interfaceMode: InterfaceMode;
    private canvas;
    readonly gl: THREE.WebGLRenderer;
    maxLod: DetailLevel;
    config: Immutable<RendererConfig>;
    settings: SettingsManager;
    topics: ReadonlyArray<Topic> | undefined;
    topicsByName: ReadonlyMap<string, Topic> | undefined;
    parameters: ReadonlyMap<string, ParameterValue> | undefined;
    variables: ReadonlyMap<string, VariableValue>;
    sceneExtensions: Map<string, SceneExtension<Renderable<import("./Renderable").BaseUserData>, THREE.Event>>;
    schemaHandlers: Map<string, RendererSubscription<unknown>[]>;
    topicHandlers: Map<string, RendererSubscription<unknown>[]>;
    private customLayerActions;
    private scene;
    private dirLight;
    private hemiLight;
    input: Input;
    readonly outlineMaterial: THREE.LineBasicMaterial;
    readonly instancedOutlineMaterial: InstancedLineMaterial;
    private cameraStateSettings;
    measurementTool: MeasurementTool;
    publishClickTool: PublishClickTool;
    private perspectiveCamera;
    private orthographicCamera;
    private cameraGroup;
    private aspect;
    private controls;
    followMode: FollowMode;
    unfollowPoseSnapshot: Pose | undefined;
    ros: boolean;
    private picker;
    private selectionBackdrop;
    private selectedRenderable;
    colorScheme: "dark" | "light";
    modelCache: ModelCache;
    transformTree: TransformTree;
    coordinateFrameList: SelectEntry[];
    currentTime: bigint;
    fixedFrameId: string | undefined;
    renderFrameId: string | undefined;
    followFrameId: string | undefined;
    labelPool: LabelPool;
    markerPool: MarkerPool;
    sharedGeometry: SharedGeometry;
    private _prevResolution;
    private _pickingEnabled;
    private _isUpdatingCameraState;
    private _animationFrame?;
    private _cameraSyncError;
    private _devicePixelRatioMediaQuery?;
    constructor(canvas: HTMLCanvasElement, config: Immutable<RendererConfig>, interfaceMode: InterfaceMode);
    private _onDevicePixelRatioChange;
    private _watchDevicePixelRatio;
    dispose(): void;
    cameraSyncError(): undefined | string;
    setCameraSyncError(error: undefined | string): void;
    getPixelRatio(): number;
    /**
     *
     * @param currentTime what renderer.currentTime will be set to
     */
    setCurrentTime(newTimeNs: bigint): void;
    /**
     * Updates renderer state according to seek delta. Handles clearing of future state and resetting of allFrames cursor if seeked backwards
     * Should be called after `setCurrentTime` as been called
     * @param oldTime used to determine if seeked backwards
     */
    handleSeek(oldTimeNs: bigint): void;
    /**
     * Clears:
     *  - Rendered objects (a backfill is performed to ensure that they are regenerated with new messages from current frame)
     *  - Errors in settings. Messages that caused errors in the past are cleared, but will be re-added if they are still causing errors when read in.
     *  - [Optional] Transform tree. This should be set to true when a seek to a previous time is performed in order to flush potential future state to the newly set time.
     *  - [Optional] allFramesCursor. This is the cursor that iterates through allFrames up to currentTime. It should be reset when seeking backwards to avoid keeping future state.
     * @param {Object} params - modifiers to the clear operation
     * @param {boolean} params.clearTransforms - whether to clear the transform tree. This should be set to true when a seek to a previous time is performed in order
     * order to flush potential future state to the newly set time.
     * @param {boolean} params.resetAllFramesCursor - whether to reset the cursor for the allFrames array.
     */
    clear({ clearTransforms, resetAllFramesCursor, }?: {
        clearTransforms?: boolean;
        resetAllFramesCursor?: boolean;
    }): void;
    private _allFramesCursor;
    private _resetAllFramesCursor;
    /**
     * Iterates through allFrames and handles messages with a receiveTime <= currentTime
     * @param allFrames - array of all preloaded messages
     * @returns {boolean} - whether the allFramesCursor has been updated and new messages were read in
     */
    handleAllFramesMessages(allFrames?: readonly MessageEvent<unknown>[]): boolean;
    private addSceneExtension;
    updateConfig(updateHandler: (draft: RendererConfig) => void): void;
    addSchemaSubscriptions<T>(schemaNames: Iterable<string>, subscription: RendererSubscription<T> | MessageHandler<T>): void;
    addTopicSubscription<T>(topic: string, subscription: RendererSubscription<T> | MessageHandler<T>): void;
    addCustomLayerAction(options: {
        layerId: string;
        label: string;
        icon?: SettingsIcon;
        handler: (instanceId: string) => void;
    }): void;
    private defaultFrameId;
    /** Enable or disable object selection mode */
    setPickingEnabled(enabled: boolean): void;
    /** Update the color scheme and background color, rebuilding any materials as necessary */
    setColorScheme(colorScheme: "dark" | "light", backgroundColor: string | undefined): void;
    /** Update the list of topics and rebuild all settings nodes when the identity
     * of the topics list changes */
    setTopics(topics: ReadonlyArray<Topic> | undefined): void;
    setParameters(parameters: ReadonlyMap<string, ParameterValue> | undefined): void;
    setVariables(variables: ReadonlyMap<string, VariableValue>): void;
    updateCustomLayersCount(): void;
    /** Translate a CameraState to the three.js coordinate system */
    private _updateCameras;
    setCameraState(cameraState: CameraState): void;
    getCameraState(): CameraState;
    setSelectedRenderable(selection: PickedRenderable | undefined): void;
    private activeCamera;
    addMessageEvent(messageEvent: Readonly<MessageEvent<unknown>>): void;
    /** Match the behavior of `tf::Transformer` by stripping leading slashes from
     * frame_ids. This preserves compatibility with earlier versions of ROS while
     * not breaking any current versions where:
     * > tf2 does not accept frame_ids starting with "/"
     * Source: <http://wiki.ros.org/tf2/Migration#tf_prefix_backwards_compatibility>
     */
    normalizeFrameId(frameId: string): string;
    addCoordinateFrame(frameId: string): void;
    private addFrameTransform;
    private addTransformMessage;
    addTransform(parentFrameId: string, childFrameId: string, stamp: bigint, translation: Vector3, rotation: Quaternion, errorSettingsPath?: string[]): void;
    removeTransform(childFrameId: string, parentFrameId: string, stamp: bigint): void;
    animationFrame: () => void;
    queueAnimationFrame(): void;
    private frameHandler;
    private resizeHandler;
    private clickHandler;
    private handleFrameTransform;
    private handleFrameTransforms;
    private handleTFMessage;
    private handleTransformStamped;
    private handleTopicsAction;
    private handleCustomLayersAction;
    private _pickSingleObject;
    /** Tracks the number of frames so we can recompute the defaultFrameId when frames are added. */
    private _lastTransformFrameCount;
    private _updateFrames;
    updateFollowMode(newFollowMode: FollowMode): void;
    private _updateResolution;
}
export {};
